#!/usr/bin/env python3
"""A demonstration identified from Python, as a notebook would: the model and the estimator
config once, then an (N, 7) array of t + wrench in, the steps, the beliefs and the plan out.

  cmake --build build --target cfid_python cfid        # the module, into build/python/
  build/bin/cfid model build config/tasks/rect_corner_2d.yaml -o rect.cfm
  PYTHONPATH=build/python python3 examples/python/identify_demo.py rect.cfm config/demos/rect_corner_2d.csv
"""
import sys

import numpy as np

import cfid

model_path, demo_path = sys.argv[1], sys.argv[2]
model = cfid.load_model(model_path)
print(model)

# Any (N, 7) float array works: t, fx, fy, fz, tx, ty, tz (here read from a demo CSV).
wrenches = np.loadtxt(demo_path, delimiter=",", comments="#", skiprows=2)
ident = cfid.Identifier(model_path, config="config/estimator.yaml")
result = ident.identify(wrenches, source=demo_path)

for step in result.steps:
    print(f"{step['t_start']:7.3f} - {step['t_end']:7.3f} s  {step['cf']:30s} confidence {step['confidence']:.2f}")

# The belief per CF and sample (columns in result.cf_names' order), e.g. the CF most believed
# at each sample in contact, and how long each CF led.
in_contact = result.p_none < 0.5
leader = np.argmax(result.beliefs[in_contact], axis=1)
dt = np.median(np.diff(result.t))
for i in np.unique(leader):
    print(f"{result.cf_names[i]:30s} led {np.sum(leader == i) * dt:6.2f} s")

# The plan, checked against the model (as `cfid plan check` does), and written.
problems = cfid.check_plan(result.plan, model)
print("plan check:", "ok" if not problems else problems)
result.plan.write("plan_from_python.yaml")
