#!/usr/bin/python3
"""Draws the Safe SQP figures of the thesis's section 8.3 (figures 8.2-8.7)
from run logs of version 3 (step lines with "tau" and "sqp", a header with
"timing"), and writes the reproduction's markdown.

  plot_sqp.py fig82 LOG_VARIABLE LOG_FIXED -o OUT.png
      figure 8.2: the step length s_j^x - c^x at every touchdown with the
      maximal step (+-L/2, the CoM region), the CoM velocity c_dot^x against
      time with the fixed-timing speed caps (docs/planner.md, "The speed
      cap") and the reference, the step durations against time; the run with
      variable step duration and the fixed-timing run on the same crowd.
  plot_sqp.py fig83 LOG -o OUT.png [--snapshots T1,T2,...]
      figure 8.3: every footprint of the walk (rotated, filled), snapshots in
      the style of scripts/plot_run.py --snapshots (default: SNAPSHOT_COUNT
      times spread over the run), the support foot's yaw against time.
  plot_sqp.py cumulative LOG... -o OUT.png
      figures 8.4-8.7: the cumulative share of problems against CPU time
      (the QP solves and the whole SQP), factorizations and Newton iterations
      (to termination and to the first feasible iterate); factorizations per
      problem index with their lower bound. One series per log.
  plot_sqp.py report DIR OUT.md
      the markdown of scripts/reproduce_sqp.sh from its output folder DIR
      (OUT.md keeps what is written below its "<!-- tables end -->" line).

A "problem" is a step line whose "sqp" is not null (a fresh plan); its
fields are those of SqpStats (server/planner/include/safewalk/planner/types.hpp).
The thesis is N. Bohórquez Dorante, "Design of safe control laws for the
locomotion of biped robots", PhD thesis, Université Grenoble Alpes, 2018.

Needs Debian's python3-matplotlib and python3-numpy; run with /usr/bin/python3.
Exit status 0 done, 1 bad content (not a version-3 run log, no SQP
statistics), 2 bad usage.
"""

import argparse
import csv
import glob
import json
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import plot_run  # noqa: E402  (the run-log reader and the snapshot drawing: one piece of code)
import results  # noqa: E402  (rates with intervals, paired rows, the thesis's tables 8.5/8.6)

import numpy as np  # noqa: E402

plt = plot_run.plt
Polygon = plot_run.Polygon
LogError = plot_run.LogError
UsageError = plot_run.UsageError

MIN_VERSION = 3            # the run-log version with "tau", "sqp" and the header's "timing"
SQP_FIELDS = ("method", "newton_iterations", "first_feasible_iteration", "relaxed", "factorizations",
              "factorization_lower_bound", "termination", "qp_ms", "total_ms")
# docs/planner.md, "The speed cap": the fixed-timing caps of the walking formulation (tau = 0.1 s, N_s = 8).
SMOOTH_SPEED_CAP = 0.4286     # m/s: L / ((N_s - 1) tau), the gait the MPC walks
MEAN_VELOCITY_WINDOW = 10.0   # s: figures 8.4-8.7's mean velocity, the second half of the 20 s walks
OPEN_LOOP_SPEED_CAP = 0.4889  # m/s: the jerky open-loop gait that exploits the sampling
PERIODIC_FROM = 50         # problems: section 8.3.3's walk is periodic after about 50 problems
SNAPSHOT_COUNT = 4         # fig83's default snapshots, at 1/5 ... 4/5 of the run
FIGURE_WIDTH = 9.0         # in
PANEL_HEIGHT = 2.4         # in: one time panel
VARIABLE_COLOUR = "tab:blue"
FIXED_COLOUR = "tab:gray"
CAP_COLOUR = "magenta"
REFERENCE_COLOUR = "tab:green"
SERIES_COLOURS = ["tab:blue", "tab:orange", "tab:green", "tab:red", "tab:purple", "tab:brown"]
TIME_EPS = 1e-9            # s: two touchdowns closer than this are one

# gids of the drawn artists (what the tests look up)
GID_STEP_LENGTH = "step_length"          # Line2D per run: s_j^x - c^x at the touchdowns
GID_MAX_STEP = "max_step"                # Line2D: +-L/2
GID_VELOCITY = "velocity"                # Line2D per run: c_dot^x against t
GID_SPEED_CAP = "speed_cap"              # Line2D: +-SMOOTH_SPEED_CAP, +-OPEN_LOOP_SPEED_CAP
GID_DURATION = "step_duration"           # Line2D per run: step durations at their touchdowns
GID_FOOTPRINT = "footprint"              # Polygon, filled: a foot of the walk
GID_YAW = "yaw"                          # Line2D: the support foot's yaw (degrees) against t
GID_CDF = "cdf"                          # Line2D: a cumulative share (label says which)
GID_FACTORIZATIONS = "factorizations"    # Line2D: factorizations per problem index
GID_LOWER_BOUND = "lower_bound"          # Line2D: their lower bound per problem index


# ---- reading --------------------------------------------------------------------

def read_v3(path):
    """The run log at `path` (plot_run.read_log), refused unless version >= 3."""
    log = plot_run.read_log(path)
    version = log.header.get("version")
    if not isinstance(version, int) or version < MIN_VERSION:
        raise LogError("%s: run log version %s has no step timing and no Safe SQP statistics (version %d "
                       "needed: a log of a build whose planner varies the step duration and rotation)"
                       % (path, version, MIN_VERSION))
    if not isinstance(log.header.get("timing"), dict):
        raise LogError("%s: the header has no \"timing\" object (version 3 run log)" % path)
    return log


def problems(log):
    """The SqpStats of every fresh plan, in order; LogError when there is none
    or one lacks a field."""
    out = []
    for s in log.steps:
        sqp = s.get("sqp")
        if sqp is None:
            continue
        missing = [k for k in SQP_FIELDS if k not in sqp] if isinstance(sqp, dict) else list(SQP_FIELDS)
        if missing:
            raise LogError("%s: the step line at t = %g s has an \"sqp\" without %s" % (log.path, s["t"],
                                                                                      ", ".join(missing)))
        out.append(sqp)
    if not out:
        raise LogError("%s: no step line has Safe SQP statistics (\"sqp\" is null on every line)" % log.path)
    return out


def cumulative_share(values, total=None):
    """(x, share): the distinct values sorted and the share of `total`
    (default len(values)) problems with a value <= x."""
    v = np.sort(np.asarray(values, dtype=float))
    n = len(v) if total is None else total
    if len(v) == 0:
        return np.array([]), np.array([])
    x = np.unique(v)
    return x, np.searchsorted(v, x, side="right") / float(n)


def share_at_most(values, k, total=None):
    """The share of problems whose value is <= k (out of `total`, default all)."""
    n = len(values) if total is None else total
    return sum(1 for v in values if v <= k) / float(n) if n else float("nan")


def sqp_data(log):
    """The per-problem arrays of the cumulative figures."""
    ps = problems(log)
    return {
        "qp_ms": np.array([p["qp_ms"] for p in ps], dtype=float),
        "total_ms": np.array([p["total_ms"] for p in ps], dtype=float),
        "factorizations": np.array([p["factorizations"] for p in ps], dtype=int),
        "lower_bound": np.array([p["factorization_lower_bound"] for p in ps], dtype=int),
        "newton_iterations": np.array([p["newton_iterations"] for p in ps], dtype=int),
        "first_feasible": np.array([p["first_feasible_iteration"] for p in ps], dtype=int),
        "relaxed": np.array([bool(p["relaxed"]) for p in ps]),
        "termination": [p["termination"] for p in ps],
        "method": sorted({p["method"] for p in ps}),
    }


def sqp_counts(log):
    """The counts and shares the thesis reports for figures 8.4-8.7."""
    d = sqp_data(log)
    n = len(d["newton_iterations"])
    feasible = [int(v) for v in d["first_feasible"] if v >= 1]
    terminations = {}
    for t in d["termination"]:
        t = t or "(none)"
        terminations[t] = terminations.get(t, 0) + 1
    return {
        "problems": n,
        "method": ", ".join(d["method"]),
        "feasible_within_1": share_at_most(feasible, 1, n),
        "feasible_within_2": share_at_most(feasible, 2, n),
        "feasible_within_5": share_at_most(feasible, 5, n),
        "feasible_within_10": share_at_most(feasible, 10, n),
        "never_feasible": (n - len(feasible)) / float(n),
        "relaxed": float(np.mean(d["relaxed"])),
        "max_newton_iterations": int(d["newton_iterations"].max()),
        "max_first_feasible": max(feasible) if feasible else None,
        "factorizations_at_most_1": share_at_most(list(d["factorizations"]), 1),
        "median_factorizations": float(np.median(d["factorizations"])),
        "median_lower_bound": float(np.median(d["lower_bound"])),
        "lower_bound_zero": share_at_most(list(d["lower_bound"]), 0),
        "lower_bound_zero_periodic": (share_at_most(list(d["lower_bound"][PERIODIC_FROM:]), 0)
                                      if n > PERIODIC_FROM else None),
        "qp_share_of_total": (float(d["qp_ms"].sum() / d["total_ms"].sum()) if d["total_ms"].sum() > 0
                              else None),
        "terminations": terminations,
        "mean_velocity": mean_velocity(log),
    }


def mean_velocity(log, window=MEAN_VELOCITY_WINDOW):
    """The CoM's mean velocity (x, y) over the log's last `window` seconds: the
    displacement between the first and the last step line of that window over
    their time apart; None when the window holds fewer than two lines."""
    steps = [s for s in log.steps if s["t"] >= log.steps[-1]["t"] - window] if log.steps else []
    if len(steps) < 2 or steps[-1]["t"] <= steps[0]["t"]:
        return None
    dt = steps[-1]["t"] - steps[0]["t"]
    return tuple((steps[-1]["com"][i] - steps[0]["com"][i]) / dt for i in (0, 1))


def touchdowns(log):
    """Every step made (the support foot changes; the starting foot is not a
    step): {t, foot, step_x = s^x - c^x at that line, duration (until the
    next touchdown; None for the last foot)}."""
    out = []
    previous = log.steps[0]["support"]
    for s in log.steps[1:]:
        f = s["support"]
        if abs(f["start_time"] - previous["start_time"]) > TIME_EPS or not plot_run.same_foot(f, previous):
            out.append({"t": s["t"], "foot": f, "step_x": f["x"] - s["com"][0], "duration": None})
        previous = f
    for a, b in zip(out, out[1:]):
        a["duration"] = b["foot"]["start_time"] - a["foot"]["start_time"]
    return out


def max_step(log):
    """The maximal |s_j^x - c^x| at a touchdown: half the CoM region's length
    (7.11b, +-L/2 forward of the new foot)."""
    return 0.5 * log.robot["stride_L"]


def nominal_step_duration(log):
    """N_s tau with the configured tau (the fixed-timing step)."""
    return log.header["samples_per_step"] * log.tau


def reference_speed(log):
    """The first velocity goal's x (None without one)."""
    for g in log.header.get("goals", []):
        if g.get("mode") == "GOAL_VELOCITY":
            return g["velocity"][0]
    return None


def fig82_data(log):
    """The arrays figure 8.2 draws for one run."""
    tds = touchdowns(log)
    done = [d for d in tds if d["duration"] is not None]
    return {
        "touchdown_t": np.array([d["t"] for d in tds]),
        "step_x": np.array([d["step_x"] for d in tds]),
        "t": np.array([s["t"] for s in log.steps]),
        "velocity_x": np.array([s["com_vel"][0] for s in log.steps]),
        "duration_t": np.array([d["t"] for d in done]),
        "duration": np.array([d["duration"] for d in done]),
        # the followed plan's period; the header's tau on lines that follow no plan
        "tau": np.array([s["tau"] if s.get("tau") is not None else log.tau for s in log.steps]),
    }


def fig82_counts(log):
    """What section 8.3.1 reports: the fastest backward CoM velocity, the
    step durations (shortest, share below nominal), the step lengths."""
    d = fig82_data(log)
    nominal = nominal_step_duration(log)
    durations = d["duration"]
    return {
        "min_velocity_x": float(d["velocity_x"].min()),
        "max_velocity_x": float(d["velocity_x"].max()),
        "steps": len(d["step_x"]),
        "min_step_x": float(d["step_x"].min()) if len(d["step_x"]) else None,
        "max_abs_step_x": float(np.abs(d["step_x"]).max()) if len(d["step_x"]) else None,
        "min_duration": float(durations.min()) if len(durations) else None,
        "shorter_than_nominal": (float(np.mean(durations < nominal - 1e-6)) if len(durations) else None),
        "nominal_duration": nominal,
        "min_tau": float(d["tau"].min()),
        "max_tau": float(d["tau"].max()),
        "outcome": (log.summary or {}).get("outcome"),
        "end_time": (log.summary or {}).get("end_time", log.steps[-1]["t"]),
    }


def yaw_counts(log):
    """Section 8.3.2: the support foot's yaw over the run (degrees)."""
    yaws = np.degrees([s["support"]["theta"] for s in log.steps])
    tds = touchdowns(log)
    rel = [abs(math.degrees(b["foot"]["theta"] - a["foot"]["theta"])) for a, b in zip(tds, tds[1:])]
    return {"max_abs_yaw": float(np.abs(yaws).max()), "final_yaw": float(yaws[-1]),
            "turning_steps": sum(1 for d in tds if abs(d["foot"]["theta"]) > 1e-6), "steps": len(tds),
            "max_relative_yaw": max(rel) if rel else 0.0,
            "outcome": (log.summary or {}).get("outcome"),
            "end_time": (log.summary or {}).get("end_time", log.steps[-1]["t"])}


# ---- figure 8.2 -----------------------------------------------------------------

def build_fig82(variable, fixed):
    """Three panels sharing t: step lengths, c_dot^x, step durations; returns the figure."""
    plot_run.publication_style()
    fig, (top, mid, bottom) = plt.subplots(3, 1, sharex=True, figsize=(FIGURE_WIDTH, 3 * PANEL_HEIGHT + 0.8),
                                           constrained_layout=True)
    runs = [(variable, "variable step duration (%s)" % os.path.basename(variable.path), VARIABLE_COLOUR, "-"),
            (fixed, "fixed timing (%s)" % os.path.basename(fixed.path), FIXED_COLOUR, "--")]
    for log, label, colour, ls in runs:
        d = fig82_data(log)
        top.plot(d["touchdown_t"], d["step_x"], ls, marker="o", ms=3, color=colour, gid=GID_STEP_LENGTH,
                 label=label)
        mid.plot(d["t"], d["velocity_x"], ls, color=colour, lw=1.0, gid=GID_VELOCITY, label=label)
        bottom.plot(d["duration_t"], d["duration"], ls, marker="o", ms=3, color=colour, gid=GID_DURATION,
                    label=label)
    for t in fig82_data(variable)["touchdown_t"]:
        top.axvline(t, color=VARIABLE_COLOUR, ls=":", lw=0.5, alpha=0.6)
    m = max_step(variable)
    for sign in (1, -1):
        top.axhline(sign * m, color=CAP_COLOUR, ls="--", lw=1.0, gid=GID_MAX_STEP,
                    label="maximal step +-L/2" if sign > 0 else None)
    top.axhline(0.0, color="red", lw=0.8)
    top.set_ylabel("s_j^x - c^x [m]")
    top.set_title("Figure 8.2: adapting the step duration (%s)" % variable.header.get("scenario"))
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    for sign in (1, -1):
        mid.axhline(sign * SMOOTH_SPEED_CAP, color=CAP_COLOUR, ls="--", lw=1.0, gid=GID_SPEED_CAP,
                    label="fixed-timing cap %.2f m/s" % SMOOTH_SPEED_CAP if sign > 0 else None)
        mid.axhline(sign * OPEN_LOOP_SPEED_CAP, color=CAP_COLOUR, ls=":", lw=1.0, gid=GID_SPEED_CAP,
                    label="jerky-gait cap %.2f m/s" % OPEN_LOOP_SPEED_CAP if sign > 0 else None)
    ref = reference_speed(variable)
    if ref is not None:
        mid.axhline(ref, color=REFERENCE_COLOUR, ls="-.", lw=1.0, label="reference %.2f m/s" % ref)
    mid.set_ylabel("c_dot^x [m/s]")
    mid.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    nominal = nominal_step_duration(variable)
    timing = variable.header["timing"]
    bottom.axhline(nominal, color="black", ls="--", lw=0.8, label="nominal %.2f s" % nominal)
    n_s = variable.header["samples_per_step"]
    for key in ("tau_min", "tau_max"):
        if timing.get(key) is not None:
            bottom.axhline(n_s * timing[key], color=CAP_COLOUR, ls=":", lw=0.8,
                           label="N_s tau_min, N_s tau_max" if key == "tau_min" else None)
    bottom.set_ylabel("step duration [s]")
    bottom.set_xlabel("t [s]")
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    for ax in (top, mid, bottom):
        ax.grid(True, alpha=0.3)
    return fig


# ---- figure 8.3 -----------------------------------------------------------------

def default_snapshot_times(log):
    t0, t1 = log.steps[0]["t"], log.steps[-1]["t"]
    return [t0 + (k + 1) * (t1 - t0) / (SNAPSHOT_COUNT + 1) for k in range(SNAPSHOT_COUNT)]


def walk_feet(log):
    """Every foot of the walk once (the starting support first)."""
    feet = [log.steps[0]["support"]] + [d["foot"] for d in touchdowns(log)]
    return feet


def build_fig83(log, times=None):
    """Footprints of the walk, snapshots (plot_run.draw_snapshot), yaw
    against t; returns the figure. The snapshot panels carry
    plot_run.GID_SNAPSHOT, in the order of `times`."""
    plot_run.publication_style()
    times = times or default_snapshot_times(log)
    steps = [log.step_at(t) for t in times]
    ncols = min(len(steps), plot_run.SNAPSHOT_COLUMNS)
    nrows = int(math.ceil(len(steps) / float(ncols)))
    fig = plt.figure(figsize=(FIGURE_WIDTH, 2.6 + nrows * 3.4 + PANEL_HEIGHT), constrained_layout=True)
    grid = fig.add_gridspec(2 + nrows, ncols, height_ratios=[2.6] + [3.4] * nrows + [PANEL_HEIGHT])
    top = fig.add_subplot(grid[0, :])
    robot = log.robot
    l, w = robot["foot_length"], robot["foot_width"]
    feet = walk_feet(log)
    for i, f in enumerate(feet):
        top.add_patch(Polygon(plot_run.foot_polygon(f, l, w), closed=True, fill=True,
                              facecolor=plot_run.SIDE_COLOUR[f["side"]], edgecolor="black", lw=0.4, alpha=0.7,
                              gid=GID_FOOTPRINT))
    for side in ("left", "right"):
        top.plot([], [], "s", color=plot_run.SIDE_COLOUR[side], ms=7, label="%s feet" % side)
    com = np.array([s["com"] for s in log.steps])
    top.plot(com[:, 0], com[:, 1], "-", color="black", lw=0.6, alpha=0.6, label="CoM")
    xs = [p[0] for f in feet for p in plot_run.foot_polygon(f, l, w)]
    ys = [p[1] for f in feet for p in plot_run.foot_polygon(f, l, w)]
    margin = max(l, w)
    top.set_xlim(min(xs) - margin, max(xs) + margin)
    top.set_ylim(min(ys) - margin, max(ys) + margin)
    plot_run.style_axes(top)
    top.set_title("Figure 8.3: adapting the rotation of the steps (%s, %d steps)"
                  % (log.header.get("scenario"), len(feet) - 1))
    top.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    xlim, ylim = plot_run.snapshot_limits(log, steps)
    first = None
    for k, step in enumerate(steps):
        ax = fig.add_subplot(grid[1 + k // ncols, k % ncols], sharex=first, sharey=first)
        first = first or ax
        plot_run.draw_snapshot(ax, log, step, legend=(k == 0))
        ax.set_gid(plot_run.GID_SNAPSHOT)
        plot_run.style_axes(ax)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
    yaw_ax = fig.add_subplot(grid[1 + nrows, :])
    t = [s["t"] for s in log.steps]
    yaw_ax.plot(t, np.degrees([s["support"]["theta"] for s in log.steps]), "-", color="black", gid=GID_YAW,
                label="support foot")
    yaw_ax.set_xlabel("t [s]")
    yaw_ax.set_ylabel("yaw [deg]")
    yaw_ax.grid(True, alpha=0.3)
    handles, labels = first.get_legend_handles_labels()
    yaw_ax.legend(handles + yaw_ax.get_legend_handles_labels()[0],
                  labels + yaw_ax.get_legend_handles_labels()[1],
                  loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return fig


# ---- figures 8.4-8.7 ------------------------------------------------------------

def series_label(log):
    h = log.header
    return "%s, %s" % (h.get("scenario"), h["timing"].get("sqp_method"))


def build_cumulative(logs):
    """Four panels, one series per log; returns the figure."""
    plot_run.publication_style()
    fig, axes = plt.subplots(2, 2, figsize=(FIGURE_WIDTH + 2, 6.5), constrained_layout=True)
    (cpu, fact), (newton, per_problem) = axes
    for k, log in enumerate(logs):
        d = sqp_data(log)
        colour = SERIES_COLOURS[k % len(SERIES_COLOURS)]
        name = series_label(log)
        n = len(d["newton_iterations"])
        for key, ls, what in (("qp_ms", "--", "QP solves"), ("total_ms", "-", "whole SQP")):
            x, y = cumulative_share(d[key])
            cpu.step(x, 100 * y, ls, where="post", color=colour, gid=GID_CDF, label="%s: %s" % (name, what))
        x, y = cumulative_share(d["factorizations"])
        fact.step(x, 100 * y, "-", where="post", color=colour, gid=GID_CDF, label=name)
        x, y = cumulative_share(d["newton_iterations"])
        newton.step(x, 100 * y, "-", where="post", color=colour, gid=GID_CDF,
                    label="%s: iterations to terminate" % name)
        x, y = cumulative_share([v for v in d["first_feasible"] if v >= 1], n)
        newton.step(x, 100 * y, "--", where="post", color=colour, gid=GID_CDF,
                    label="%s: first feasible iterate" % name)
        index = np.arange(1, n + 1)
        per_problem.plot(index, d["factorizations"], "-", color=colour, lw=0.8, gid=GID_FACTORIZATIONS,
                         label="%s: factorizations" % name)
        per_problem.plot(index, d["lower_bound"], ":", color=colour, lw=1.0, gid=GID_LOWER_BOUND,
                         label="%s: lower bound" % name)
    cpu.set_xlabel("CPU time [ms] (an indication)")
    fact.set_xlabel("active-set factorizations")
    newton.set_xlabel("Newton iterations")
    for ax in (cpu, fact, newton):
        ax.set_ylabel("problems [%]")
        ax.set_ylim(0, 102)
    per_problem.set_xlabel("problem")
    per_problem.set_ylabel("factorizations")
    for ax in axes.flat:
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=6, frameon=False)
    fig.suptitle("Problems solved (figures 8.4-8.7): " + "; ".join(series_label(log) for log in logs))
    return fig


# ---- the reproduction's markdown ---------------------------------------------------

TABLES_END = "<!-- tables end -->"
# Section 8.3's numbers: what the thesis reports for each figure.
THESIS_FIG82_MIN_VELOCITY = -0.75  # m/s: the backward speed at nominal step duration (8.3.1)
THESIS_FIG82_CROWD_SPEED = -1.5    # m/s: the people of table 8.7
THESIS_SQP = {  # figure: (scenario, method, what the thesis says)
    "8.4": ("sqp_walk", "safe", {"feasible_within_1": 1.00, "factorizations_at_most_1": 0.65,
                                 "lower_bound_zero_periodic": 1.00}),
    "8.5": ("sqp_walk", "line_search", {"feasible_within_5": 1.00}),
    "8.6": ("sqp_crowd", "safe", {"feasible_within_1": 0.92, "feasible_within_2": 1.00}),
    "8.7": ("sqp_crowd", "line_search", {"feasible_within_5": 0.92, "feasible_within_10": 0.98,
                                         "never_feasible": 0.02}),
}
SQP_ROWS = [("feasible_within_1", "feasible after 1 Newton iteration %"),
            ("feasible_within_2", "feasible within 2 iterations %"),
            ("feasible_within_5", "feasible within 5 iterations %"),
            ("feasible_within_10", "feasible within 10 iterations %"),
            ("never_feasible", "never feasible %"),
            ("relaxed", "relaxed (6.43) %"),
            ("factorizations_at_most_1", "at most 1 factorization %"),
            ("lower_bound_zero", "lower bound 0 %"),
            ("lower_bound_zero_periodic", "lower bound 0 after problem %d %%" % PERIODIC_FROM)]


def describe_timing(log):
    """The run's timing settings (the header's "timing") in one line."""
    t = log.header["timing"]
    n_s = log.header["samples_per_step"]

    def num(key, scale=1.0, digits=3):
        v = t.get(key)
        return "?" if v is None else ("%%.%dg" % digits) % (scale * v)
    return ("`%s`: N_s dtau = %s ms, dtheta = %s deg, tau in [%s, %s] s (steps of %s-%s s), sqp %s "
            "(warm start %s, tolerance %s, at most %s iterations)" % (
                os.path.basename(log.path), num("step_duration_interval", 1000), num("step_rotation_interval"),
                num("tau_min"), num("tau_max"), num("tau_min", n_s), num("tau_max", n_s), t.get("sqp_method"),
                t.get("sqp_warm_start"), num("sqp_tolerance"), t.get("sqp_max_iterations")))


def percent(v):
    return "-" if v is None else "%.0f" % (100 * v)


def maybe_log(path):
    """The version-3 log at path, or None (with a note) when absent or refused."""
    if not os.path.exists(path):
        return None, "%s: not run" % os.path.basename(path)
    try:
        return read_v3(path), None
    except LogError as e:
        return None, str(e)


def ours_text(counts, key, text=None):
    """Our cell: text(counts[key]) (default: the value), "-" without data."""
    if counts is None or counts.get(key) is None:
        return "-"
    return text(counts[key]) if text else str(counts[key])


def report(root, out_md, figures="figures"):
    """The markdown of scripts/reproduce_sqp.sh from its folder `root`; every
    table is written with the thesis's numbers, ours "-" where a run is missing."""
    runs = os.path.join(root, "runs")
    params = results.load(os.path.join(root, "params.json")) or {}
    lines = ["# The thesis's section 8.3 reproduced: variable step duration and rotation (Safe SQP)", "",
             "<!-- written by scripts/plot_sqp.py report (scripts/reproduce_sqp.sh); edit below the "
             "tables-end line -->", "",
             "    scripts/reproduce_sqp.sh 100 2            # seeds 1 2 3 (SAFEWALK_SQP_SEEDS), about 40 min: out/sqp/, "
             "docs/figures/fig_8_2.png ... fig_8_7.png, this page",
             "    SAFEWALK_SQP_RESUME=1 scripts/reproduce_sqp.sh 100 2   # keep the runs already complete",
             "    scripts/reproduce_sqp.sh --check          # everything on 2 crowds of 3 s (out/sqp-check/)",
             "    scripts/plot_sqp.py fig82|fig83|cumulative LOG... -o OUT.png   # one figure from run logs",
             "",
             "Configurations: `config/tables/8.7.yaml`, `8.8.yaml`, `8.9.yaml`, and the variants derived "
             "from their effective configuration (`safewalk-server --print-config`) with one key changed, "
             "named in the file name (`out/sqp/configs/`). Figures 8.2-8.7 are single runs of "
             "`safewalk-sim` in lockstep with `safewalk-server` (the run logs in `out/sqp/runs/`); the rates "
             "are `safewalk-eval`'s. Counts and rates, not milliseconds: the thesis's times are of an "
             "Octave implementation, ours are an indication only. The design: [safe_sqp.md](safe_sqp.md); "
             "metrics and intervals: [results.md](results.md) (\"Metrics\")."]
    if params:
        lines += ["", "This page: %s crowds per evaluation, seeds %s, --jobs %s%s." % (
            params.get("crowds"), params.get("seeds"), params.get("jobs"),
            " (check mode: 3 s runs, tiny sizes; not a result)" if params.get("check") else "")]
    lines.append("")
    notes = []

    def run_log(name):
        log, why = maybe_log(os.path.join(runs, name + ".jsonl"))
        if why:
            notes.append(why)
        return log

    # Figure 8.2
    variable, fixed = run_log("fig82_variable"), run_log("fig82_fixed")
    v = fig82_counts(variable) if variable else None
    f = fig82_counts(fixed) if fixed else None
    lines += ["## Figure 8.2: adapting the step duration (table 8.7, `fast_crowd.yaml`)", "",
              "![figure 8.2](%s/fig_8_2.png)" % figures, "",
              "The same crowd (16 people walking at %.1f m/s against the robot) walked with table 8.7's "
              "step-duration box (40 ms, variable) and with the same configuration at zero width (fixed). "
              "Top: s_j^x - c^x at each touchdown with the maximal step +-L/2; middle: c_dot^x with the "
              "fixed-timing speed caps of [planner.md](planner.md) (\"The speed cap\") and the reference; "
              "bottom: the time spent on each foot, with N_s tau_min and N_s tau_max. The thesis: nominal "
              "0.8 s steps while nobody is in view (2 s), backwards 2-16 s, first longer steps only "
              "(about %.2f m/s at nominal duration against people at %.1f m/s), then faster steps 3-11 s, "
              "forward again at 11 s, at the reference 16-20 s." % (
                  abs(THESIS_FIG82_CROWD_SPEED), THESIS_FIG82_MIN_VELOCITY, THESIS_FIG82_CROWD_SPEED), "",
              "| figure | thesis | ours, variable | ours, fixed |", "|---|---|---|---|",
              "| fastest backward c_dot^x [m/s] | %.2f (people at %.1f) | %s | %s |" % (
                  THESIS_FIG82_MIN_VELOCITY, THESIS_FIG82_CROWD_SPEED,
                  ours_text(v, "min_velocity_x", results.fmt), ours_text(f, "min_velocity_x", results.fmt)),
              "| fixed-timing cap [m/s] | - | %.2f (jerky gait %.2f) | |" % (SMOOTH_SPEED_CAP, OPEN_LOOP_SPEED_CAP),
              "| steps made | - | %s | %s |" % (ours_text(v, "steps"), ours_text(f, "steps")),
              "| shortest step [s] (nominal 0.8) | shorter than nominal 3-11 s | %s | %s |" % (
                  ours_text(v, "min_duration", results.fmt), ours_text(f, "min_duration", results.fmt)),
              "| steps shorter than nominal %% | - | %s | %s |" % (
                  ours_text(v, "shorter_than_nominal", percent), ours_text(f, "shorter_than_nominal", percent)),
              "| tau followed [s] | - | %s | %s |" % tuple(
                  "%.3f-%.3f" % (c["min_tau"], c["max_tau"]) if c else "-" for c in (v, f)),
              "| outcome | walks through, at the reference 16-20 s | %s | %s |" % tuple(
                  "%s at %.1f s" % (c["outcome"], c["end_time"]) if c else "-" for c in (v, f)), ""]
    lines += ["Runs: " + "; ".join(describe_timing(log) for log in (variable, fixed) if log) + ".", ""] \
        if variable or fixed else []
    lines += rates_section(root, params)
    # Figure 8.3
    turning = run_log("fig83")
    y = yaw_counts(turning) if turning else None
    lines += ["## Figure 8.3: adapting the rotation of the steps (table 8.8, `turning_crowd.yaml`)", "",
              "![figure 8.3](%s/fig_8_3.png)" % figures, "",
              "20 people at 0.5 m/s against the robot, a yaw box of 30 degrees: every foot of the walk "
              "(filled), snapshots (body, foot on the ground filled, previewed steps outlined, numbered "
              "people), the support foot's yaw against time. The thesis: the robot turns several times to "
              "avoid people and turns back to 0 degrees once past the crowd, near 18 s.", "",
              "| figure | thesis | ours |", "|---|---|---|",
              "| steps rotated | several turns | %s |" % (
                  "%d of %d" % (y["turning_steps"], y["steps"]) if y else "-"),
              "| largest yaw [deg] | - | %s |" % ours_text(y, "max_abs_yaw", lambda x: "%.1f" % x),
              "| largest yaw between two steps [deg] | - | %s |" % ours_text(y, "max_relative_yaw",
                                                                             lambda x: "%.1f" % x),
              "| yaw at the end [deg] | 0 (from about 18 s) | %s |" % ours_text(y, "final_yaw", lambda x: "%.1f" % x),
              "| outcome | - | %s |" % ("%s at %.1f s" % (y["outcome"], y["end_time"]) if y else "-"), ""]
    if turning:
        lines += ["Run: %s." % describe_timing(turning), ""]
    # Figures 8.4-8.7
    lines += ["## Figures 8.4-8.7: Safe SQP against line-search SQP (table 8.9)", "",
              "Boxes of 80 ms x 30 degrees; `sqp_walk.yaml` (nobody) and `sqp_crowd.yaml` (10 people), "
              "`sqp.method` safe and line_search, 0.5 m/s reference for 20 s. Each figure: the cumulative "
              "share of problems against CPU time (QP solves dashed, whole SQP solid), factorizations and "
              "Newton iterations (to termination solid, to the first feasible iterate dashed: problems "
              "never feasible keep that curve below 100%), and the factorizations of every problem with "
              "their lower bound (the rows whose activity differs between the guess and the answer). The "
              "thesis: alone, Safe SQP feasible after one iteration for every problem, 65% with at most "
              "one factorization, the lower bound 0 after about 50 problems; line search feasible within "
              "five; in the crowd, Safe SQP 92% after one iteration and 100% after two (the 8% relaxed), "
              "line search 92% within five and 98% within ten iterations, 2% infeasible.", ""]
    counts, timings = {}, []
    for fig, (scenario, method, _) in THESIS_SQP.items():
        lines.append("![figure %s](%s/fig_%s.png)" % (fig, figures, fig.replace(".", "_")))
        log = run_log("%s_%s" % (scenario.replace("sqp_", ""), method))
        if log:
            try:
                counts[fig] = sqp_counts(log)
            except LogError as e:  # a log without SQP statistics: noted, the rest written
                notes.append(str(e))
                continue
            timings.append("figure %s %s" % (fig, describe_timing(log)))
    lines.append("")
    if timings:
        lines += ["Runs: " + "; ".join(timings) + ".", ""]

    def ours(fig, text):
        return text(counts[fig]) if fig in counts else "-"
    lines += ["| figure | " + " | ".join("%s thesis | %s ours" % (fig, fig) for fig in THESIS_SQP) + " |",
              "|---|" + "---|---|" * len(THESIS_SQP),
              "| scenario, method | " + " | ".join(
                  "%s, %s | %s" % (sc, m, ours(fig, lambda c: c["method"]))
                  for fig, (sc, m, _) in THESIS_SQP.items()) + " |",
              "| problems | " + " | ".join("- | %s" % ours(fig, lambda c: c["problems"]) for fig in THESIS_SQP) + " |"]
    for key, what in SQP_ROWS:
        lines.append("| %s | %s |" % (what, " | ".join(
            "%s | %s" % (percent(THESIS_SQP[fig][2].get(key)), ours(fig, lambda c: percent(c[key])))
            for fig in THESIS_SQP)))
    lines += ["| most Newton iterations | " + " | ".join(
                  "- | %s" % ours(fig, lambda c: c["max_newton_iterations"]) for fig in THESIS_SQP) + " |",
              "| median factorizations / lower bound | " + " | ".join(
                  "- | %s" % ours(fig, lambda c: "%g / %g" % (c["median_factorizations"], c["median_lower_bound"]))
                  for fig in THESIS_SQP) + " |",
              "| mean CoM velocity x, y over the last %g s [m/s] | " % MEAN_VELOCITY_WINDOW + " | ".join(
                  "- | %s" % ours(fig, lambda c: "%.3f, %.3f" % c["mean_velocity"] if c["mean_velocity"] else "-")
                  for fig in THESIS_SQP) + " |",
              "| terminations | " + " | ".join(
                  "- | %s" % ours(fig, lambda c: ", ".join("%s %d" % kv for kv in sorted(c["terminations"].items())))
                  for fig in THESIS_SQP) + " |", ""]
    lines += tables_section(root)
    wall = results.load(os.path.join(root, "wall_seconds.json"))
    if wall:
        lines += ["Wall clock: %d s for %d runs and %d evaluations (and the tables) with --jobs %s (a shared "
                  "machine: an indication only)." % (wall["seconds"], wall["runs"], wall["evaluations"],
                                                    wall["jobs"]), ""]
    if notes:
        lines += ["Not drawn: " + "; ".join(notes) + ".", ""]
    kept = ""
    if os.path.exists(out_md):
        with open(out_md) as f_in:
            text = f_in.read()
        if TABLES_END in text:
            kept = text.split(TABLES_END, 1)[1]
    with open(out_md, "w") as f_out:
        f_out.write("\n".join(lines) + "\n" + TABLES_END + (kept or "\n"))
    print("plot_sqp: wrote %s" % out_md)


DEFAULT_TABLE_CELLS = [("0", "0"), ("0.15", "0.10")]  # scripts/reproduce_sqp.sh's SAFEWALK_SQP_TABLE_CELLS
PAIRED_HEADER = ["| comparison | pairs | a failure % | b failure % | a only | b only | a - b, points [95%] "
                 "| McNemar p |", "|---|---|---|---|---|---|---|---|"]


def tau_range(summary):
    """'min-max' of an evaluation's periods (summary.json's plan_tau_min / _max; "-" without them)."""
    lo, hi = summary.get("plan_tau_min"), summary.get("plan_tau_max")
    return "-" if lo is None or hi is None else "%.3f-%.3f" % (lo, hi)


def rates_section(root, params):
    """Failure rates in table 8.7's crowd, variable against fixed timing, on the same crowds."""
    pooled = os.path.join(root, "rates", "pooled")
    v = results.load(os.path.join(pooled, "variable", "summary.json"))
    f = results.load(os.path.join(pooled, "fixed", "summary.json"))
    c = results.load(os.path.join(root, "rates", "paired", "variable_vs_fixed.json"))
    lines = ["### Failure rates in table 8.7's crowd", "",
             "safewalk-eval's crowds of section 8.2 with 16 people at 1.5 m/s (%s), the strategy and "
             "uncertainty settings of `8.7.yaml`, both arms on the same crowds. Rates with their 95%% Wilson "
             "interval; the paired comparison: crowds where only one arm failed, the difference with its "
             "paired-bootstrap interval, McNemar's exact test. The thesis gives no rate for this crowd."
             % params.get("lateral", "lateral speeds of safewalk-eval's generator"), "",
             "| timing | failure % [95%] | collisions % | progress [m] | backwards % | periods tau [s] "
             "| most Newton iterations | relaxed plans | runs |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, s in (("variable (table 8.7)", v), ("fixed", f)):
        if s:
            lines.append("| %s | %s | %.0f | %s | %s | %s | %s | %s | %d |" % (
                name, results.pct(s, "failure_rate"), 100 * s["collision_rate"], results.med(s, "median_progress"),
                results.pct(s, "backward_rate"), tau_range(s), s.get("sqp_iterations_max", "-"),
                s.get("sqp_relaxed", "-"), s["runs"]))
        else:
            lines.append("| %s | - | - | - | - | - | - | - | - |" % name)
    lines.append("")
    if c:
        lines += PAIRED_HEADER + [results.paired_row("variable vs fixed timing", c), ""]
    return lines


def tables_section(root):
    """Tables 8.5/8.6 with table 8.9's box beside the fixed timing (same crowds)."""
    fixed_root, sqp_root = os.path.join(root, "tables_fixed", "pooled"), os.path.join(root, "tables_8.9", "pooled")
    paired = os.path.join(root, "tables_paired")
    rows, pairs = [], []
    for strategy in results.TITLES:
        for dp in results.DP:
            for dv in results.DV:
                cell = "%s_dp%s_dv%s" % (strategy, dp, dv)
                f = results.load(os.path.join(fixed_root, cell, "summary.json"))
                s = results.load(os.path.join(sqp_root, cell, "summary.json"))
                if not (f or s) and (dp, dv) not in DEFAULT_TABLE_CELLS:
                    continue
                thesis = results.THESIS[strategy][(float(dp), float(dv))][2]
                rows.append("| %s | %s | %s | %s | %s | %s | %s |" % (
                    strategy, dp, dv, thesis, results.pct(f, "failure_rate") if f else "-",
                    results.pct(s, "failure_rate") if s else "-", tau_range(s) if s else "-"))
                c = results.load(os.path.join(paired, "%s.json" % cell))
                if c:
                    pairs.append(results.paired_row("%s, D_p %s, D_v %s: table 8.9 vs fixed" % (strategy, dp, dv), c))
    return (["## Tables 8.5/8.6 with table 8.9's box", "",
             "The crowds of tables 8.5/8.6 (16 people at 0.5 m/s, H = 1.8 s, D_fov = 4 m) walked with the "
             "configuration of table 8.9 at zero width (fixed timing) and with its box (80 ms, 30 degrees, Safe SQP), on the same "
             "crowds; failure rates with their 95% Wilson interval.", "",
             "| strategy | D_p [m] | D_v [m/s] | thesis (fixed) % | ours, fixed % [95%] | ours, table 8.9 % [95%] "
             "| table 8.9: periods tau [s] |",
             "|---|---|---|---|---|---|---|"] + rows + [""]
            + ((PAIRED_HEADER + pairs + [""]) if pairs else []) + collisions_section(root))


def collision_velocities(root, arm, cell):
    """The robot's velocity towards the person at every collision of one arm's cell, over its seeds
    (runs.csv's collision_robot_velocity; < 0: the robot moving away)."""
    values = []
    for path in sorted(glob.glob(os.path.join(root, arm, "seed*", cell, "runs.csv"))):
        with open(path) as f:
            values += [float(r["collision_robot_velocity"]) for r in csv.DictReader(f)
                       if r.get("collision_robot_velocity")]
    return values


def collisions_section(root):
    """How the robot meets the people it collides with, per arm: what the box changes in the collisions."""
    rows = []
    for strategy in results.TITLES:
        for dp, dv in DEFAULT_TABLE_CELLS:
            cell = "%s_dp%s_dv%s" % (strategy, dp, dv)
            for arm, name in (("tables_fixed", "fixed"), ("tables_8.9", "table 8.9")):
                s = results.load(os.path.join(root, arm, "pooled", cell, "summary.json"))
                if not s:
                    continue
                v = collision_velocities(root, arm, cell)
                away = sum(1 for x in v if x < -SMOOTH_SPEED_CAP)
                rows.append("| %s | %s | %s | %s | %d | %s | %s | %s | %s | %s |" % (
                    strategy, dp, dv, name, len(v), results.med(s, "median_robot_collision_velocity"),
                    "%.2f" % min(v) if v else "-", "%d" % away if v else "-",
                    results.med(s, "median_progress"), results.pct(s, "backward_rate")))
    if not rows:
        return []
    return (["### The collisions, by timing", "",
             "The robot's velocity towards the person at each collision (`collision_robot_velocity` of "
             "runs.csv; negative: moving away), its median with the bootstrap interval and its most negative "
             "value; the collisions where the robot was moving away faster than the fixed-timing cap "
             "(%.2f m/s, the mean speed of the fixed-timing gait; within a step the CoM swings above it); the median progress along the reference and "
             "the share of runs that end behind their start." % SMOOTH_SPEED_CAP, "",
             "| strategy | D_p [m] | D_v [m/s] | timing | collisions | robot velocity [m/s] | most negative "
             "| away faster than the cap | progress [m] | backwards % |",
             "|---|---|---|---|---|---|---|---|---|---|"] + rows + [""])


# ---- command line ---------------------------------------------------------------

def save(fig, out, what):
    fig.savefig(out)
    plt.close(fig)
    print("plot_sqp: wrote %s (%s)" % (out, what))


def main(argv=None):
    parser = argparse.ArgumentParser(description="the Safe SQP figures 8.2-8.7 from run logs (version 3)")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("fig82", help="figure 8.2: variable against fixed step duration")
    p.add_argument("variable")
    p.add_argument("fixed")
    p.add_argument("-o", "--output", required=True)
    p = sub.add_parser("fig83", help="figure 8.3: rotated steps, snapshots, yaw")
    p.add_argument("log")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--snapshots", type=plot_run.parse_times, default=None, metavar="T1,T2,...")
    p = sub.add_parser("cumulative", help="figures 8.4-8.7: problems solved against time, factorizations, "
                                          "iterations")
    p.add_argument("logs", nargs="+")
    p.add_argument("-o", "--output", required=True)
    p = sub.add_parser("report", help="the markdown of scripts/reproduce_sqp.sh")
    p.add_argument("root")
    p.add_argument("markdown")
    p.add_argument("--figures", default="figures", help="the figures' folder, relative to the markdown")
    args = parser.parse_args(argv)
    try:
        if args.command == "fig82":
            save(build_fig82(read_v3(args.variable), read_v3(args.fixed)), args.output, "figure 8.2")
        elif args.command == "fig83":
            log = read_v3(args.log)
            if args.snapshots is not None:
                for t in args.snapshots:
                    log.step_at(t)  # a bad time before drawing anything
            save(build_fig83(log, args.snapshots), args.output, "figure 8.3")
        elif args.command == "cumulative":
            save(build_cumulative([read_v3(path) for path in args.logs]), args.output,
                 "%d series" % len(args.logs))
        else:
            report(args.root, args.markdown, args.figures)
    except UsageError as e:
        print("plot_sqp.py: %s" % e, file=sys.stderr)
        return 2
    except LogError as e:
        print("plot_sqp.py: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
