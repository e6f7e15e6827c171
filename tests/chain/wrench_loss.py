#!/usr/bin/env python3
"""FT_WRENCH loss of one cfid-estimator run: what was published against what arrived, and
against the estimator's own count (its exit summary and CF_STATUS.wrenches_lost).

  wrench_loss.py NAME --summary EST.out (--published-log WRENCH.jsonl [--published-upto N] |
                 --published-range LO HI) [--status-log ALL.jsonl] [--max-share F]

- The published seqs: those of a log's FT_WRENCH events (`chain_lcm.py dump --channel
  FT_WRENCH`, one JSON object a line), or with --published-upto N every seq from the first the
  log or the estimator saw up to N (the driver's sample count: a live driver publishes every
  seq from its first wrench on, while the logger is an instrument that may miss some), or
  LO..HI.
- What arrived: the estimator's exit summary, `N wrenches received, N lost (seq F..Z, N
  duplicates, N restarts), N steps`.
- Its count of lost wrenches (gaps in the seqs between F and Z) must equal the published seqs
  in F..Z that did not arrive plus the seqs in F..Z that were never published (holes in a
  replayed log: the estimator cannot tell them from a loss). What was lost before F or after Z
  is measured but no counter can see it.
- The last CF_STATUS of the run in --status-log (a dump of the run's whole log) must carry the
  same count when it is the final one (its steps are the summary's), and never more.
Prints one line `NAME: ...` and `loss NAME published=P lost=L counted=C unpublished=H share=S`
for scripts; exits 1
when a count disagrees, when more arrived than was published, or when the share of the
published that did not arrive exceeds --max-share.
"""
import argparse
import json
import re
import sys

SUMMARY = re.compile(r"(\d+) wrenches received, (\d+) lost \(seq (-?\d+)\.\.(-?\d+), (\d+) duplicates, "
                     r"(\d+) restarts\), (\d+) steps")


def read_summary(path):
    found = None
    with open(path) as f:
        for line in f:
            m = SUMMARY.search(line)
            if m:
                found = [int(x) for x in m.groups()]
    if found is None:
        sys.exit("%s: no exit summary ('N wrenches received, N lost (seq ...') in it" % path)
    keys = ("received", "lost", "first", "last", "duplicates", "restarts", "steps")
    return dict(zip(keys, found))


def seqs_of(path, channel="FT_WRENCH"):
    out = []
    with open(path) as f:
        for line in f:
            e = json.loads(line)
            if e.get("channel") == channel and "msg" in e:
                out.append(e["msg"]["seq"])
    return out


def final_status(path):
    last = None
    with open(path) as f:
        for line in f:
            e = json.loads(line)
            if e.get("channel") == "CF_STATUS" and "msg" in e:
                if last is None or e["msg"]["utime"] >= last["utime"]:
                    last = e["msg"]
    return last


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("name")
    ap.add_argument("--summary", required=True)
    ap.add_argument("--published-log")
    ap.add_argument("--published-upto", type=int)
    ap.add_argument("--published-range", type=int, nargs=2)
    ap.add_argument("--status-log")
    ap.add_argument("--max-share", type=float, default=0.05)
    a = ap.parse_args()
    s = read_summary(a.summary)
    if a.published_range:
        published = set(range(a.published_range[0], a.published_range[1] + 1))
    elif a.published_log:
        logged = seqs_of(a.published_log)
        if a.published_upto is not None:
            lo = min(logged + ([s["first"]] if s["received"] else []), default=a.published_upto + 1)
            published = set(range(lo, a.published_upto + 1))
        else:
            published = set(logged)
    else:
        sys.exit("--published-log or --published-range is needed")
    ok = True
    problems = []
    distinct = s["received"] - s["duplicates"]
    if s["restarts"]:
        problems.append("%d restarts of the seq count in one run" % s["restarts"])
        ok = False
    if s["received"]:
        span = set(range(s["first"], s["last"] + 1))
    else:
        span = set()
    in_span = published & span
    holes = len(span - published)                # never published, inside the estimator's span
    outside = len(published - span)              # published before its first or after its last
    lost_in_span = len(in_span) - distinct       # published, inside the span, not arrived
    measured = len(published) - distinct         # all published that did not arrive
    if lost_in_span < 0:
        problems.append("%d more wrenches arrived than were published in seq %d..%d" %
                        (-lost_in_span, s["first"], s["last"]))
        ok = False
    expected = lost_in_span + holes
    if s["lost"] != expected:
        problems.append("its count of lost wrenches is %d where the measurement says %d (%d published "
                        "in its seq span did not arrive, %d in the span were never published)" %
                        (s["lost"], expected, lost_in_span, holes))
        ok = False
    status_text = "no CF_STATUS logged"
    if a.status_log:
        st = final_status(a.status_log)
        if st is not None:
            status_text = "final CF_STATUS: %d lost at %d steps" % (st["wrenches_lost"], st["steps"])
            if st["wrenches_lost"] > s["lost"] or (st["steps"] == s["steps"] and st["wrenches_lost"] != s["lost"]):
                problems.append("CF_STATUS.wrenches_lost %d disagrees with the exit summary's %d" %
                                (st["wrenches_lost"], s["lost"]))
                ok = False
    share = measured / len(published) if published else 0.0
    print("%s: %d published, %d arrived (%d duplicates), lost by its own count %d (%s); measured "
          "%d lost = %d inside its seq span %d..%d + %d before/after it; %d never published in the "
          "span; share lost %.3f %% (bound %.1f %%)" %
          (a.name, len(published), s["received"], s["duplicates"], s["lost"], status_text,
           measured, lost_in_span, s["first"], s["last"], outside, holes, 100 * share,
           100 * a.max_share))
    if share > a.max_share:
        problems.append("%.3f %% of the published wrenches did not arrive (bound %.1f %%)" %
                        (100 * share, 100 * a.max_share))
        ok = False
    print("loss %s published=%d lost=%d counted=%d unpublished=%d share=%.6f" %
          (a.name, len(published), measured, s["lost"], holes, share))
    for p in problems:
        print("%s: %s" % (a.name, p))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
