#!/usr/bin/python3
"""A safewalk run log (JSON Lines) as a per-step CSV table: stdlib Python 3.

    export_csv.py RUN.jsonl [--out FILE.csv]

One header row, then one row per step line of the log, in order (header,
event and summary lines are left out). Columns: t, seq, the CoM state
(com_x, com_y, com_vel_*, com_acc_*), the jerk applied over [t, t + tau]
(jerk_*), cop_*, the support foot (support_x, support_y, support_theta,
support_side, support_duration, step_elapsed), the plan's status, reply,
collision_delay, collision velocities and obstacle_clearance, the measured
obstacle clearance, solve_ms, wait_ms, the solver's work, the people
observed and logged, the nearest person (its id and the distance from
the CoM to its centre, m), and from version 3 the period's tau (the
followed plan's) and the fresh plan's SQP counters (sqp_method,
sqp_newton_iterations, sqp_first_feasible_iteration, sqp_relaxed,
sqp_factorizations, sqp_factorization_lower_bound, sqp_termination; empty
without a fresh plan). Numbers are written plain (no brackets, no
quotes: PlotJuggler and spreadsheets read them); a value the line does not
have (null: e.g. the jerk of the last step, which is not planned) is an
empty cell. Units SI, as in the log.

Writes FILE.csv (--out), else RUN.csv next to the log ('-' for stdout).
Exit status 0; 1 when the log cannot be read or a line is not JSON (named
on stderr); 2 for a bad command line.
"""

import argparse
import csv
import json
import math
import os
import sys


def vec(name):
    """Columns <name>_x, <name>_y of a [x, y] field."""
    return [(f"{name}_{axis}", lambda s, i=i: (s.get(name) or [None, None])[i]) for i, axis in enumerate("xy")]


def support(field):
    return lambda s: (s.get("support") or {}).get(field)


def nearest_person(s):
    """(id, distance from the CoM to the centre) of the nearest person logged, or (None, None)."""
    com = s.get("com")
    best = (None, None)
    for p in s.get("people") or []:
        d = math.hypot(p["x"] - com[0], p["y"] - com[1])
        if best[1] is None or d < best[1]:
            best = (p["id"], d)
    return best


COLUMNS = (
    [("t", lambda s: s.get("t")), ("seq", lambda s: s.get("seq"))]
    + vec("com") + vec("com_vel") + vec("com_acc") + vec("jerk") + vec("cop")
    + [
        ("support_x", support("x")),
        ("support_y", support("y")),
        ("support_theta", support("theta")),
        ("support_side", support("side")),
        ("support_duration", support("duration")),
        ("step_elapsed", lambda s: s.get("step_elapsed")),
        ("status", lambda s: s.get("status")),
        ("reply", lambda s: s.get("reply")),
        ("collision_delay", lambda s: s.get("collision_delay")),
        ("collision_velocity_robot", lambda s: s.get("collision_velocity_robot")),
        ("collision_velocity_person", lambda s: s.get("collision_velocity_person")),
        ("obstacle_clearance", lambda s: s.get("obstacle_clearance")),
        ("measured_obstacle_clearance", lambda s: s.get("measured_obstacle_clearance")),
        ("solve_ms", lambda s: s.get("solve_ms")),
        ("wait_ms", lambda s: s.get("wait_ms")),
        ("solves", lambda s: s.get("solves")),
        ("iterations", lambda s: s.get("iterations")),
        ("active_set_changes", lambda s: s.get("active_set_changes")),
        ("observed", lambda s: s.get("observed")),
        ("people", lambda s: len(s.get("people") or [])),
        ("nearest_person_id", lambda s: nearest_person(s)[0]),
        ("nearest_person_distance", lambda s: nearest_person(s)[1]),
        ("tau", lambda s: s.get("tau")),
    ]
    + [("sqp_" + field, lambda s, field=field: (s.get("sqp") or {}).get(field))
       for field in ("method", "newton_iterations", "first_feasible_iteration", "relaxed", "factorizations",
                     "factorization_lower_bound", "termination")]
)


def cell(value):
    """Plain text of a value: '' for null, repr of floats (round-trips), str otherwise."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def rows(log_path):
    """The step lines of the log, as CSV rows."""
    with open(log_path, encoding="utf-8") as log:
        for n, text in enumerate(log, start=1):
            if not text.strip():
                continue
            try:
                line = json.loads(text)
            except json.JSONDecodeError as e:
                raise ValueError(f"{log_path}:{n}: not JSON ({e.msg})") from e
            if isinstance(line, dict) and line.get("type") == "step":
                yield [cell(get(line)) for _, get in COLUMNS]


def write(table, out):
    writer = csv.writer(out)
    writer.writerow([name for name, _ in COLUMNS])
    writer.writerows(table)


def main():
    parser = argparse.ArgumentParser(description="A safewalk run log as a per-step CSV table.")
    parser.add_argument("log", help="run log (JSON Lines, safewalk-sim --log / safewalk-eval --replay --log)")
    parser.add_argument("--out", help="CSV to write (default: the log's name with .csv; '-': stdout)")
    args = parser.parse_args()
    out_path = args.out or os.path.splitext(args.log)[0] + ".csv"
    try:
        table = list(rows(args.log))
        if out_path == "-":
            write(table, sys.stdout)
        else:
            with open(out_path, "w", newline="", encoding="utf-8") as out:
                write(table, out)
    except (OSError, ValueError) as e:
        print(f"export_csv.py: {e}", file=sys.stderr)
        return 1
    if out_path != "-":
        print(f"{len(table)} steps -> {out_path}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
