#!/usr/bin/env python3
"""A copy of a demo folder as a worse robot would record it.

    benchmarks/perturb_demos.py SRC_DIR DST_DIR [--drop 0.2] [--burst-ms 50-500]
                                [--grip-offset X,Y,Z] [--seed 1]

--drop: each demo_XXX.motion.csv loses bursts of rows (each a uniform length in --burst-ms
at 1 kHz, placed at random) until that share of its rows is gone: a robot state stream that
stalls. --grip-offset (m, in B's frame): B's frame is believed that far from where it is, so
the wrench is taken about the wrong point (torque - d x f) and the motion file gives the pose
of the believed frame (p + R d). Files not changed are linked. Score the copy with
`cfid eval --demos DST_DIR --task-per-demo [--motion]`.
"""
import argparse
import os
import random
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--drop", type=float, default=0.0)
    ap.add_argument("--grip-offset", default="0,0,0")
    ap.add_argument("--burst-ms", default="50-500")
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if not 0 <= a.drop < 1:
        sys.exit("perturb_demos: --drop must be in [0, 1)")
    d = [float(x) for x in a.grip_offset.split(",")]
    if len(d) != 3:
        sys.exit("perturb_demos: --grip-offset: expected X,Y,Z in m")
    offset = any(v != 0 for v in d)
    lo, hi = (int(x) for x in a.burst_ms.split("-"))
    os.makedirs(a.dst, exist_ok=True)
    rng = random.Random(a.seed)
    for name in sorted(os.listdir(a.src)):
        src = os.path.join(a.src, name)
        dst = os.path.join(a.dst, name)
        if os.path.lexists(dst):
            os.remove(dst)
        is_motion = name.endswith(".motion.csv")
        is_wrench = name.endswith(".csv") and not is_motion and not name.endswith(".labels.csv")
        if not ((is_motion and (a.drop > 0 or offset)) or (is_wrench and offset)):
            os.symlink(os.path.abspath(src), dst)
            continue
        with open(src) as f:
            lines = f.read().splitlines()
        comments = [l for l in lines if l.startswith("#")]
        lines = [l for l in lines if l and not l.startswith("#")]
        header, rows = lines[0], lines[1:]
        cols = header.split(",")
        if is_wrench:
            i = {c: cols.index(c) for c in ("fx", "fy", "fz", "tx", "ty", "tz")}
            out = []
            for r in rows:
                v = r.split(",")
                f = [float(v[i[c]]) for c in ("fx", "fy", "fz")]
                # torque about the believed origin: t - d x f
                dxf = (d[1] * f[2] - d[2] * f[1], d[2] * f[0] - d[0] * f[2], d[0] * f[1] - d[1] * f[0])
                for k, c in enumerate(("tx", "ty", "tz")):
                    v[i[c]] = "%.6f" % (float(v[i[c]]) - dxf[k])
                out.append(",".join(v))
            with open(dst, "w") as fo:
                fo.writelines(l + "\n" for l in comments + [header] + out)
            print(f"{name}: torques about an origin off by {a.grip_offset} m")
            continue
        if offset:
            i = {c: cols.index(c) for c in ("px", "py", "pz", "qw", "qx", "qy", "qz")}
            moved = []
            for r in rows:
                v = r.split(",")
                w, x, y, z = (float(v[i[c]]) for c in ("qw", "qx", "qy", "qz"))
                rot = ((1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)),
                       (2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)),
                       (2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)))
                for k, c in enumerate(("px", "py", "pz")):
                    v[i[c]] = "%.7f" % (float(v[i[c]]) + sum(rot[k][j] * d[j] for j in range(3)))
                moved.append(",".join(v))
            rows = moved
        keep = [True] * len(rows)
        gone, target = 0, int(a.drop * len(rows))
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
        print(f"{name}: {gone} of {len(rows)} rows dropped" + (", grip offset" if offset else ""))


if __name__ == "__main__":
    main()
