#!/usr/bin/python3
"""The solver's worst periods of safewalk-eval outputs.

  worst_period.py runs ROOT [TOP]
      over every ROOT/*/runs.csv (a seed of scripts/reproduce_tables.sh: out/tables/seed1):
      the distribution of the per-run maxima (solve_ms_max, solves_max,
      iterations_max, changes_max: the largest of one period / one solve;
      period_iterations_max, period_changes_max: the largest sums over
      one period's solves, when the runs have them)
      by strategy, the TOP (default 5) runs of largest solve_ms_max, and per
      strategy the run with the largest period in counts
      (period_iterations_max, then period_changes_max; deterministic)
  worst_period.py log LOG.jsonl [TOP]
      over the step lines of a run log (safewalk-eval --replay DIR --crowd I
      --log LOG.jsonl): the TOP periods of largest solve_ms, then the TOP of
      most iterations (then changes), with their status, solves,
      iterations, active-set changes and message

solve_ms is wall clock (indicative); the counts are deterministic.
"""
import csv
import glob
import json
import os
import sys

COUNTS = ("solves_max", "iterations_max", "changes_max")
PERIOD_COUNTS = ("period_iterations_max", "period_changes_max")  # absent from older outputs


def percentile(values, q):
    """The q-quantile (0..1) by the nearest rank of sorted values."""
    if not values:
        return None
    s = sorted(values)
    return s[min(len(s) - 1, max(0, int(round(q * (len(s) - 1)))))]


def number(cell):
    return float(cell) if cell not in ("", None) else None


def load_runs(root):
    runs = []
    for path in sorted(glob.glob(os.path.join(root, "*", "runs.csv"))):
        setting = os.path.basename(os.path.dirname(path))
        strategy = setting.split("_dp")[0]
        with open(path) as f:
            for row in csv.DictReader(f):
                missing = [c for c in ("solve_ms_max",) + COUNTS if c not in row]
                if missing:
                    sys.exit("worst_period: %s has no column %s" % (path, ", ".join(missing)))
                row["setting"], row["strategy"] = setting, strategy
                runs.append(row)
    if not runs:
        sys.exit("worst_period: no %s/*/runs.csv" % root)
    return runs


def report_runs(root, top):
    runs = load_runs(root)
    print("%d runs in %s" % (len(runs), root))
    counts = COUNTS + tuple(c for c in PERIOD_COUNTS if all(r.get(c) for r in runs))
    columns = ("solve_ms_max",) + counts
    print("%-20s %5s  " % ("strategy", "runs") + "  ".join("%-26s" % (c + " p50/p99/max") for c in columns))
    for strategy in sorted({r["strategy"] for r in runs}) + ["all"]:
        rows = [r for r in runs if strategy in ("all", r["strategy"])]
        cells = []
        for c in columns:
            v = [x for x in (number(r[c]) for r in rows) if x is not None]
            cells.append("%-26s" % "/".join("%.4g" % percentile(v, q) for q in (0.5, 0.99, 1.0)) if v else "-")
        print("%-20s %5d  " % (strategy, len(rows)) + "  ".join(cells))
    timed = [r for r in runs if number(r["solve_ms_max"]) is not None]
    timed.sort(key=lambda r: -number(r["solve_ms_max"]))
    print("\nruns of the largest solve_ms_max (replay: safewalk-eval --replay %s/SETTING --crowd INDEX --log L)"
          % root)
    for r in timed[:top]:
        print("  %-32s crowd %3s  solve_ms_max %8.3f  solves_max %3s  iterations_max %5s  changes_max %5s  %s"
              % (r["setting"], r["index"], number(r["solve_ms_max"]), r["solves_max"], r["iterations_max"],
                 r["changes_max"], r["outcome"]))
    for c in counts:
        worst = max(runs, key=lambda r: number(r[c]) or 0)
        print("largest %-21s %6s: %s crowd %s" % (c, worst[c], worst["setting"], worst["index"]))
    if all(c in counts for c in PERIOD_COUNTS):
        print("\nlargest period per strategy (period_iterations_max, then period_changes_max)")
        for strategy in sorted({r["strategy"] for r in runs}):
            rows = [r for r in runs if r["strategy"] == strategy]
            worst = max(rows, key=lambda r: (number(r[PERIOD_COUNTS[0]]) or 0, number(r[PERIOD_COUNTS[1]]) or 0))
            print("  %-20s %-32s crowd %3s  period iterations %5s  changes %5s  %s"
                  % (strategy, worst["setting"], worst["index"], worst[PERIOD_COUNTS[0]], worst[PERIOD_COUNTS[1]],
                     worst["outcome"]))


def report_log(path, top):
    steps = []
    with open(path) as f:
        for line in f:
            j = json.loads(line)
            if j.get("type") == "step" and j.get("reply") == "fresh" and j.get("solve_ms") is not None:
                steps.append(j)
    if not steps:
        sys.exit("worst_period: %s has no fresh plan" % path)
    def line(j):
        return ("  t %6.2f  solve_ms %8.3f  solves %3s  iterations %5s  changes %5s  observed %3s  %s  %s"
                % (j["t"], j["solve_ms"], j.get("solves"), j.get("iterations"), j.get("active_set_changes"),
                   j.get("observed"), j.get("status"), j.get("message", "")))
    steps.sort(key=lambda j: -j["solve_ms"])
    print("%d fresh plans in %s; the %d slowest:" % (len(steps), path, min(top, len(steps))))
    for j in steps[:top]:
        print(line(j))
    steps.sort(key=lambda j: (-(j.get("iterations") or 0), -(j.get("active_set_changes") or 0)))
    print("the %d largest in counts (iterations, then changes):" % min(top, len(steps)))
    for j in steps[:top]:
        print(line(j))


def main(argv):
    if len(argv) < 3 or argv[1] not in ("runs", "log"):
        sys.exit(__doc__)
    top = int(argv[3]) if len(argv) > 3 else 5
    if argv[1] == "runs":
        report_runs(argv[2], top)
    else:
        report_log(argv[2], top)


if __name__ == "__main__":
    main(sys.argv)
