#!/usr/bin/env python3
"""A copy of a demo folder as a worse robot would record it.

    benchmarks/perturb_demos.py SRC_DIR DST_DIR [--drop 0.2] [--burst-ms 50-500]
                                [--grip-offset X,Y,Z] [--rate HZ] [--seed 1]

--drop: each demo_XXX.motion.csv loses bursts of rows (each a uniform length in --burst-ms
at 1 kHz, placed at random) until that share of its rows is gone: a robot state stream that
stalls. --grip-offset (m, in B's frame): B's frame is believed that far from where it is, so
the wrench is taken about the wrong point (torque - d x f) and the motion file gives the pose
of the believed frame (p + R d). Files not changed are linked. Score the copy with
`cfid eval --demos DST_DIR --task-per-demo [--motion]`.
--rate (Hz): the wrench and motion files resampled to another sensor rate (labels stay: they
are scored by time). Below the source rate by an integer factor: every n-th row. Above it:
linear interpolation with fresh white noise on the wrench at the physics sets' sensor noise
(0.05 N, 0.002 N m per axis), since interpolated noise is smoother than a sensor's.
"""
import argparse
import math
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
    ap.add_argument("--rate", type=float, default=0.0)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    if a.rate < 0 or not math.isfinite(a.rate):
        sys.exit("perturb_demos: --rate must be a positive rate in Hz")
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
        if a.rate > 0 and (is_motion or is_wrench):
            if a.drop > 0 or offset:
                sys.exit("perturb_demos: --rate goes alone (not with --drop or --grip-offset)")
            resample(src, dst, a.rate, is_wrench, rng)
            continue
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


def resample(src, dst, rate, is_wrench, rng):
    with open(src) as f:
        lines = f.read().splitlines()
    comments = [l for l in lines if l.startswith("#")]
    lines = [l for l in lines if l and not l.startswith("#")]
    header, rows = lines[0], [[float(x) for x in l.split(",")] for l in lines[1:]]
    cols = header.split(",")
    ti = cols.index("t")
    if len(rows) < 2:
        sys.exit(f"perturb_demos: {src}: fewer than two rows")
    dts = sorted(rows[k + 1][ti] - rows[k][ti] for k in range(len(rows) - 1))
    source = 1.0 / dts[len(dts) // 2]
    out = []
    if rate < source:
        n = round(source / rate)
        if n < 2 or abs(source / rate - n) > 0.01:
            sys.exit(f"perturb_demos: {src}: {source:.1f} Hz to {rate:.1f} Hz is no integer factor")
        out = rows[::n]
        fmt = lambda r: ",".join("%.6f" % x if c == "t" else "%.7g" % x for c, x in zip(cols, r))
    else:
        n = round(rate / source)
        if n < 2 or abs(rate / source - n) > 0.01:
            sys.exit(f"perturb_demos: {src}: {source:.1f} Hz to {rate:.1f} Hz is no integer factor")
        noise = {c: (0.05 if c in ("fx", "fy", "fz") else 0.002) for c in ("fx", "fy", "fz", "tx", "ty", "tz")}
        for a, b in zip(rows, rows[1:]):
            for j in range(n):
                s = j / n
                r = [x + s * (y - x) for x, y in zip(a, b)]
                if is_wrench:
                    r = [x + rng.gauss(0, noise[c]) if c in noise else x for c, x in zip(cols, r)]
                elif "qw" in cols:
                    q = [cols.index(c) for c in ("qw", "qx", "qy", "qz")]
                    norm = math.sqrt(sum(r[k] * r[k] for k in q))
                    for k in q:
                        r[k] /= norm
                out.append(r)
        out.append(rows[-1])
        fmt = lambda r: ",".join("%.7f" % x if c == "t" else "%.7g" % x for c, x in zip(cols, r))
    with open(dst, "w") as f:
        f.writelines(l + "\n" for l in comments + [header] + [fmt(r) for r in out])
    print(f"{os.path.basename(src)}: {source:.0f} Hz -> {rate:.0f} Hz, {len(rows)} -> {len(out)} rows")


if __name__ == "__main__":
    main()
