#!/usr/bin/env python3
"""K-fold cross-validation of estimator settings over `cfid eval --results` files.

    cv.py [--folds K] [--decoder NAME] POINT::RESULTS.csv[,RESULTS.csv...] ...

Each POINT names one candidate setting (a config of the estimator); its RESULTS files hold one
row per demonstration and decoder (several files: e.g. one per filter seed, averaged per
demonstration). Rows of decoder variants (`cfid eval --decoder-grid`: decoder "viterbi|KEY=V")
are points of their own, named POINT|KEY=V. Demonstrations are dealt to folds by their sorted index (i % K). For every fold
the point with the best score on the other K-1 folds is chosen (score: exact sequences, then
frame accuracy), and the held-out fold is scored with it. Printed: the choice and held-out
figures per fold, their mean (the cross-validated figure), and the held-out figures per
demonstrated sequence. With a single point, the folds only split the figures.
"""
import argparse
import collections
import csv
import sys


def read_points(specs, decoder):
    points = collections.OrderedDict()
    for spec in specs:
        # "::" because point names hold "KEY=V" and so do the folders named after them.
        if "::" not in spec:
            sys.exit(f"cv.py: '{spec}': expected POINT::RESULTS.csv[,RESULTS.csv...]")
        name, files = spec.split("::", 1)
        found = False
        for path in files.split(","):
            try:
                with open(path, newline="") as f:
                    for row in csv.DictReader(f):
                        method, _, variant = row["decoder"].partition("|")
                        if method != decoder:
                            continue
                        found = True
                        point = name + ("|" + variant if variant else "")
                        points.setdefault(point, collections.defaultdict(list))[row["demo"]].append(row)
            except OSError as e:
                sys.exit(f"cv.py: {path}: {e.strerror}")
            except KeyError as e:
                sys.exit(f"cv.py: {path}: no column {e}")
        if not found:
            sys.exit(f"cv.py: {name}: no rows for decoder '{decoder}'")
    demos = None
    for name, per_demo in points.items():
        these = sorted(per_demo)
        if demos is None:
            demos = these
        elif these != demos:
            sys.exit(f"cv.py: {name}: its demonstrations differ from the first point's")
    return points, demos


def summary(per_demo, demos):
    """Mean exact rate, frame accuracy, edit distance over demos (rows averaged per demo)."""
    ex = fr = ed = 0.0
    for d in demos:
        rows = per_demo[d]
        ex += sum(int(r["exact"]) for r in rows) / len(rows)
        fr += sum(float(r["frame_accuracy"]) for r in rows) / len(rows)
        ed += sum(int(r["edit_distance"]) for r in rows) / len(rows)
    n = max(1, len(demos))
    return ex / n, fr / n, ed / n


def print_by_sequence(rows_of):
    by_seq = collections.defaultdict(list)
    for rows in rows_of.values():
        by_seq[rows[0]["demonstrated"]].append(rows)
    for seq, group in sorted(by_seq.items(), key=lambda kv: (-len(kv[1]), kv[0])):
        ex = sum(sum(int(r["exact"]) for r in rows) / len(rows) for rows in group) / len(group)
        fr = sum(sum(float(r["frame_accuracy"]) for r in rows) / len(rows) for rows in group) / len(group)
        print(f"  {len(group):3d}  exact {ex:.2f}  frames {fr:.3f}  {seq.replace(';', ' -> ')}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--folds", type=int, default=5)
    ap.add_argument("--decoder", default="viterbi")
    ap.add_argument("--best", action="store_true",
                    help="print only the name of the point best on all demonstrations")
    ap.add_argument("--summary", action="store_true",
                    help="print only the figures on all demonstrations, per demonstrated sequence")
    ap.add_argument("--only", help="with --summary: print this point alone")
    ap.add_argument("points", nargs="+")
    a = ap.parse_args()
    if a.folds < 2:
        sys.exit("cv.py: --folds: must be >= 2")
    points, demos = read_points(a.points, a.decoder)
    if a.best:
        print(max(points, key=lambda p: summary(points[p], demos)[:2]))
        return
    if a.summary:
        for name, per_demo in points.items():
            if a.only and name != a.only:
                continue
            ex, fr, ed = summary(per_demo, demos)
            print(f"{name}: {len(demos)} demonstrations: exact {ex:.3f} frames {fr:.3f} edit {ed:.2f}")
            print_by_sequence({d: per_demo[d] for d in demos})
        return
    if len(demos) < a.folds:
        sys.exit(f"cv.py: {len(demos)} demonstrations, fewer than {a.folds} folds")
    folds = [[d for i, d in enumerate(demos) if i % a.folds == k] for k in range(a.folds)]
    held = []
    chosen_for = {}
    print(f"{len(demos)} demonstrations, {a.folds} folds, {len(points)} points, decoder {a.decoder}")
    for k, fold in enumerate(folds):
        train = [d for d in demos if d not in fold]
        best = max(points, key=lambda p: summary(points[p], train)[:2])
        ex, fr, ed = summary(points[best], fold)
        held.append((ex, fr, ed, len(fold)))
        for d in fold:
            chosen_for[d] = best
        print(f"fold {k}: chose {best:<24} held out {len(fold):3d}: exact {ex:.3f} frames {fr:.3f} edit {ed:.2f}")
    n = len(held)
    print(f"cross-validated (mean of held-out folds): exact {sum(h[0] for h in held) / n:.3f} "
          f"frames {sum(h[1] for h in held) / n:.3f} edit {sum(h[2] for h in held) / n:.2f}")
    # Per demonstrated sequence, each demonstration scored with its fold's choice.
    print("held out, per demonstrated sequence:")
    print_by_sequence({d: points[chosen_for[d]][d] for d in demos})
    if len(points) > 1:
        print("every point on all demonstrations (not cross-validated):")
        for name, per_demo in points.items():
            if a.only and name != a.only:
                continue
            ex, fr, ed = summary(per_demo, demos)
            print(f"  {name:<24} exact {ex:.3f} frames {fr:.3f} edit {ed:.2f}")


if __name__ == "__main__":
    main()
