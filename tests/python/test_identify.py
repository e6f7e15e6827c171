#!/usr/bin/env python3
"""The Python module against the `cfid identify` CLI on the bundled demonstration
(config/demos/rect_corner_2d.csv): the same steps (CF, times, confidence) and the same plan
text but its `created:` and `source:` lines; the plan reads back and checks clean against the
model, a broken one does not; bad arrays are ValueError naming the problem."""
import os
import subprocess
import sys
import tempfile

import numpy as np

import cfid

src = os.environ.get("CFID_SOURCE_DIR", ".")
bindir = os.environ.get("CFID_BIN", "build/bin")
demo = os.path.join(src, "config/demos/rect_corner_2d.csv")
task = os.path.join(src, "config/tasks/rect_corner_2d.yaml")
config = os.path.join(src, "config/estimator.yaml")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what)


def plan_lines(text):
    return [l for l in text.splitlines() if not l.startswith(("created:", "source:"))]


with tempfile.TemporaryDirectory() as tmp:
    model_path = os.path.join(tmp, "rect.cfm")
    subprocess.run([f"{bindir}/cfid", "model", "build", task, "-o", model_path, "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)
    cli_plan = os.path.join(tmp, "cli.yaml")
    subprocess.run([f"{bindir}/cfid", "identify", "--model", model_path, "--demo", demo,
                    "--config", config, "--plan", cli_plan, "--quiet"],
                   check=True, stdout=subprocess.DEVNULL)

    model = cfid.load_model(model_path)
    ident = cfid.Identifier(model_path, config=config)
    wrenches = cfid.read_demo(demo)
    # The CSV read by numpy gives the same array as the module's reader.
    check(np.array_equal(wrenches, np.loadtxt(demo, delimiter=",", comments="#", skiprows=2)),
          "read_demo differs from numpy.loadtxt")
    r = ident.identify(wrenches, source=os.path.basename(demo))

    cli = cfid.read_plan(cli_plan)
    got = [(s["cf"], s["t_start"], s["t_end"]) for s in r.plan.steps]
    # The CLI's plan went through the file's 6 significant digits: compare the texts, and
    # the steps through a round trip of the module's own plan.
    mine = os.path.join(tmp, "py.yaml")
    r.plan.write(mine)
    back = cfid.read_plan(mine)
    want = [(s["cf"], s["t_start"], s["t_end"]) for s in cli.steps]
    check([(s["cf"], s["t_start"], s["t_end"]) for s in back.steps] == want,
          f"steps differ:\n python {got}\n cli    {want}")
    check(plan_lines(r.plan.to_yaml()) == plan_lines(open(cli_plan).read()),
          "plan text differs from the CLI's (beyond created: and source:)")
    check(len(want) >= 2, f"only {len(want)} steps identified")
    check(r.beliefs.shape == (len(wrenches), model.n_cf), f"beliefs shape {r.beliefs.shape}")
    check(np.allclose(r.beliefs.sum(axis=1) + r.p_none, 1.0, atol=1e-6), "beliefs and p_none do not sum to 1")
    check(r.cf_names == model.cf_names, "cf_names are not the model's")
    check(cfid.check_plan(cli, model) == [], f"the CLI's plan does not check: {cfid.check_plan(cli, model)}")

    # A plan naming a CF the model does not have is a problem check_plan names.
    broken = os.path.join(tmp, "broken.yaml")
    text = open(cli_plan).read()
    first_cf = cli.steps[0]["cf"]
    open(broken, "w").write(text.replace(f'cf: "{first_cf}"', 'cf: "B.v9/A.e9"', 1))
    problems = cfid.check_plan(cfid.read_plan(broken), model)
    check(any("B.v9/A.e9" in p for p in problems), f"broken plan: {problems}")

    # Bad input: ValueError naming it.
    for bad, words in [(wrenches[:, :6], "(N, 7)"), (np.vstack([wrenches[:3], [[np.nan] * 7]]), "row 3"),
                       (wrenches[::-1], "does not increase")]:
        try:
            ident.identify(bad)
            check(False, f"no error for bad input ({words})")
        except ValueError as e:
            check(words in str(e), f"error '{e}' does not say '{words}'")
    try:
        cfid.load_model(os.path.join(tmp, "missing.cfm"))
        check(False, "no error for a missing model")
    except (ValueError, OSError) as e:
        check("missing.cfm" in str(e), f"missing model: '{e}'")

if failures:
    sys.exit(1)
print(f"ok: {len(want)} steps as the CLI's: " + "; ".join(s for s, _, _ in want))
