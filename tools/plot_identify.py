#!/usr/bin/env python3
"""Draws what `cfid identify --plot` computed, like the paper's Fig. 7 and 8 stacked:
the wrench over time, the belief per CF, and the identified sequence as a band (with the
true labels beside it when given).

usage: plot_identify.py DATA.csv OUT.png
DATA.csv is written by cfid identify: '# cf <index> <name>' comment lines, then columns
t,fx,fy,fz,tx,ty,tz,p_none,p0..p<n-1>,identified,label (CF index; -1 none; -2 no label).
"""
import csv
import sys


def main(argv):
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        from matplotlib.patches import Patch
    except ImportError:
        print("plot_identify.py: matplotlib is missing (run scripts/setup.sh or pip install matplotlib)",
              file=sys.stderr)
        return 1
    names, dim, task = [], 2, ""
    rows = []
    with open(argv[1]) as f:
        lines = [l for l in f]
    body = []
    for l in lines:
        if l.startswith("# cf "):
            _, _, idx, name = l.rstrip("\n").split(" ", 3)
            names.append(name)
        elif l.startswith("# dim "):
            dim = int(l.split()[2])
        elif l.startswith("# task "):
            task = l.rstrip("\n")[7:]
        elif not l.startswith("#"):
            body.append(l)
    reader = csv.DictReader(body)
    cols = {k: [] for k in reader.fieldnames}
    for r in reader:
        for k in cols:
            cols[k].append(float(r[k]))
    t = cols["t"]
    xlabel = "t [s]"
    n_cf = len(names)
    has_labels = any(v != -2 for v in cols["label"])
    fig, axes = plt.subplots(3, 1, sharex=True, figsize=(11, 8.5),
                             gridspec_kw={"height_ratios": [3, 3, 1.2 if has_labels else 0.7]})
    ax = axes[0]
    force = ["fx", "fy"] + (["fz"] if dim == 3 else [])
    torque = ["tz"] if dim == 2 else ["tx", "ty", "tz"]
    for k in force:
        ax.plot(t, cols[k], lw=0.8, label=k + " [N]")
    ax2 = ax.twinx()
    for k in torque:
        ax2.plot(t, cols[k], lw=0.8, ls="--", color="C%d" % (3 + torque.index(k)), label=k + " [N m]")
    ax.set_ylabel("force [N]")
    ax2.set_ylabel("torque [N m]")
    h1, l1 = ax.get_legend_handles_labels()
    h2, l2 = ax2.get_legend_handles_labels()
    ax.legend(h1 + h2, l1 + l2, loc="upper left", fontsize=8, ncol=6)
    ax.set_title(f"{task}: measured wrench (B's frame)")
    cmap = plt.get_cmap("tab20" if n_cf > 10 else "tab10")
    colour = lambda c: cmap(c % cmap.N)
    ax = axes[1]
    for c in range(n_cf):
        p = cols[f"p{c}"]
        if max(p) > 0.05:
            ax.plot(t, p, lw=1.0, color=colour(c), label=f"CF{c} {names[c]}")
    ax.plot(t, cols["p_none"], lw=0.8, color="0.6", ls=":", label="no contact")
    ax.set_ylim(-0.02, 1.02)
    ax.set_ylabel("belief")
    ax.legend(loc="upper left", fontsize=7, ncol=2)
    ax = axes[2]
    bands = [("identified", 1.0)] + ([("label", 0.0)] if has_labels else [])
    used = set()
    for key, y in bands:
        v = cols[key]
        start = 0
        for k in range(1, len(t) + 1):
            if k == len(t) or v[k] != v[start]:
                c = int(v[start])
                if c >= 0:
                    ax.broken_barh([(t[start], t[k - 1] - t[start] + 1e-3)], (y, 0.8), color=colour(c))
                    used.add(c)
                start = k
    ax.set_yticks([y + 0.4 for _, y in bands])
    ax.set_yticklabels([k if k != "label" else "true labels" for k, _ in bands])
    ax.set_xlabel(xlabel)
    ax.legend(handles=[Patch(color=colour(c), label=f"CF{c} {names[c]}") for c in sorted(used)],
              loc="upper left", fontsize=7, ncol=3, bbox_to_anchor=(0, -0.6))
    fig.tight_layout()
    fig.savefig(argv[2], dpi=110)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
