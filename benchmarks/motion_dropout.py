#!/usr/bin/env python3
"""A copy of a demo folder whose motion files lose a share of their samples in bursts.

    benchmarks/motion_dropout.py SRC_DIR DST_DIR [--share 0.2] [--burst-ms 50-500] [--seed 1]

Every file of SRC_DIR is linked into DST_DIR except demo_XXX.motion.csv, which is rewritten
without bursts of rows (each burst a uniform length in --burst-ms, placed at random) until
--share of its rows are gone: a robot state stream that stalls. Score the copy with
`cfid eval --demos DST_DIR --task-per-demo --motion`.
"""
import argparse
import os
import random
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--share", type=float, default=0.2)
    ap.add_argument("--burst-ms", default="50-500")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if not 0 <= a.share < 1:
        sys.exit("motion_dropout: --share must be in [0, 1)")
    lo, hi = (int(x) for x in a.burst_ms.split("-"))
    os.makedirs(a.dst, exist_ok=True)
    rng = random.Random(a.seed)
    for name in sorted(os.listdir(a.src)):
        src = os.path.join(a.src, name)
        dst = os.path.join(a.dst, name)
        if os.path.lexists(dst):
            os.remove(dst)
        if not name.endswith(".motion.csv"):
            os.symlink(os.path.abspath(src), dst)
            continue
        with open(src) as f:
            lines = f.read().splitlines()
        header, rows = lines[0], lines[1:]
        keep = [True] * len(rows)
        gone, target = 0, int(a.share * len(rows))
        while gone < target:
            length = rng.randint(lo, hi)  # rows, at 1 kHz one per ms
            start = rng.randrange(len(rows))
            for i in range(start, min(start + length, len(rows))):
                if keep[i]:
                    keep[i] = False
                    gone += 1
        with open(dst, "w") as f:
            f.write(header + "\n")
            f.writelines(r + "\n" for r, k in zip(rows, keep) if k)
        print(f"{name}: {gone} of {len(rows)} rows dropped")


if __name__ == "__main__":
    main()
