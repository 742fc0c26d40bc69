#!/usr/bin/python3
"""Checks scripts/plot_sqp.py against synthetic run logs of version 3 whose
content the test chooses: the drawn data (the lines' x and y, the footprints'
corners) and the counts the markdown reports equal what the test computes
from the lines it wrote, and bad logs (version 2, no SQP statistics, an sqp
object without a field) give one line and exit 1, never a traceback.

    test_plot_sqp.py SCRATCH_DIR [unittest arguments]

Run by ctest through test_sim_plot_sqp (tests/sim/test_plot_sqp.cpp).
"""

import json
import math
import os
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "plot_sqp.py")
sys.path.insert(0, os.path.dirname(SCRIPT))

import plot_sqp  # noqa: E402
import plot_run  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

SCRATCH = None
EXACT = 1e-12        # drawn from the logged doubles
GEOMETRY = 1e-9      # m: corners recomputed by the test
N_S = 8              # samples per step of the synthetic walk
STEPS = 9            # feet after the starting one (more than PERIODIC_FROM problems)
FOOT_LENGTH, FOOT_WIDTH, STRIDE_L = 0.24, 0.14, 0.30
# The periods of the synthetic walk: every foot k is walked with its own tau.
TAUS = [0.1, 0.08, 0.12, 0.09, 0.1, 0.11, 0.07, 0.1, 0.13, 0.06]
YAWS = [0.0, 0.1, 0.25, 0.25, -0.1, 0.0, 0.05, 0.05, -0.2, 0.0]  # rad, foot k
# Per problem (a line whose index is not a multiple of NO_PLAN_EVERY has one):
NO_PLAN_EVERY = 5
NEWTON = [1, 1, 2, 1, 3, 1, 4]
FIRST_FEASIBLE = [1, 1, 2, -1, 3, 1, 2]
FACTORIZATIONS = [0, 1, 5, 2, 0, 7, 1, 3]
LOWER_BOUND = [0, 0, 3, 1, 0, 2, 0]


def header(version=3, timing=True):
    h = {"type": "header", "version": version, "tau": 0.1, "scenario": "synthetic", "seed": 1,
         "strategy": "mitigation", "map": None, "obstacle_radius": 0.5, "duration": 10.0, "driver": "test",
         "robot": {"com_height": 0.8, "gravity": 9.81, "foot_length": FOOT_LENGTH, "foot_width": FOOT_WIDTH,
                   "stride_W": 0.3, "stride_L": STRIDE_L, "d0": 0.01, "robot_radius": 0.5, "person_radius": 0.5},
         "samples_per_step": N_S, "horizon_samples": 18, "fov": 4.0, "perception_range": 10.0,
         "goals": [{"t": 0.0, "mode": "GOAL_VELOCITY", "velocity": [0.5, 0.0], "position": [0, 0],
                    "max_speed": 0.5}]}
    if timing:
        h["timing"] = {"step_duration_interval": 0.08, "step_rotation_interval": 30.0, "tau_min": 0.06,
                       "tau_max": 0.14, "sqp_method": "safe", "sqp_warm_start": "two_steps",
                       "sqp_tolerance": 1e-6, "sqp_max_iterations": 10}
    return h


def sqp(i):
    return {"method": "safe", "newton_iterations": NEWTON[i % len(NEWTON)],
            "first_feasible_iteration": FIRST_FEASIBLE[i % len(FIRST_FEASIBLE)], "relaxed": i % 3 == 0,
            "factorizations": FACTORIZATIONS[i % len(FACTORIZATIONS)],
            "factorization_lower_bound": LOWER_BOUND[i % len(LOWER_BOUND)],
            "termination": "feasible" if FIRST_FEASIBLE[i % len(FIRST_FEASIBLE)] > 0 else "max_iterations",
            "qp_ms": 0.5 + 0.25 * (i % 4), "total_ms": 1.0 + 0.5 * (i % 6)}


def synthetic(version=3, timing=True, with_sqp=True):
    """The lines of a walk of STEPS + 1 feet, N_S lines each; foot k lasts
    N_S TAUS[k], has yaw YAWS[k]; returns (lines, feet)."""
    feet, lines, t, x = [], [header(version, timing)], 0.0, 0.0
    for k in range(STEPS + 1):
        foot = {"x": 0.2 * k + 0.01 * k * k, "y": 0.1 if k % 2 == 0 else -0.1, "theta": YAWS[k],
                "side": "left" if k % 2 == 0 else "right", "start_time": t, "duration": N_S * TAUS[k]}
        feet.append(foot)
        for j in range(N_S):
            i = len(lines) - 1
            v = 0.3 * math.sin(0.7 * i) - 0.1
            step = {"type": "step", "t": t, "seq": i, "com": [x, 0.02 * math.cos(i)], "com_vel": [v, 0.01],
                    "com_acc": [0.0, 0.0], "jerk": [0.0, 0.0], "cop": [x, 0.0],
                    "support": dict(foot), "step_elapsed": j * TAUS[k], "status": "PLAN_OK",
                    "tau": TAUS[k], "plan_footsteps": [dict(foot)], "horizon": [[x, 0.0], [x + 0.05, 0.0]],
                    "people": [{"id": 3, "x": x + 2.0, "y": 0.5, "vx": -0.5, "vy": 0.0, "radius": 0.5}],
                    "sqp": sqp(i) if with_sqp and i % NO_PLAN_EVERY else None}
            lines.append(step)
            t += TAUS[k]
            x += v * TAUS[k]
    lines.append({"type": "summary", "outcome": "no_failure", "end_time": t})
    return lines, feet


def write(name, lines):
    path = os.path.join(SCRATCH, name)
    with open(path, "w") as f:
        for line in lines:
            f.write(json.dumps(line) + "\n")
    return path


def gid_lines(ax, gid):
    return [a for a in ax.lines if a.get_gid() == gid and isinstance(a, Line2D)]


def run(*args):
    return subprocess.run([sys.executable, SCRIPT] + list(args), capture_output=True, text=True)


def ecdf_points(values, total):
    """The test's own cumulative share: for every distinct value v, the share of `total` <= v."""
    xs = sorted(set(values))
    return xs, [sum(1 for u in values if u <= x) / float(total) for x in xs]


class Fig82(unittest.TestCase):
    def test_steps_velocity_and_durations_are_the_logs(self):
        lines_v, feet = synthetic()
        lines_f, _ = synthetic()
        path_v, path_f = write("variable.jsonl", lines_v), write("fixed.jsonl", lines_f)
        fig = plot_sqp.build_fig82(plot_sqp.read_v3(path_v), plot_sqp.read_v3(path_f))
        top, mid, bottom = fig.axes[:3]
        steps = lines_v[1:-1]
        # touchdowns: feet 1..STEPS, at the first line on each
        first_lines = [steps[k * N_S] for k in range(1, STEPS + 1)]
        expected_t = [s["t"] for s in first_lines]
        expected_x = [feet[k]["x"] - first_lines[k - 1]["com"][0] for k in range(1, STEPS + 1)]
        step_lines = gid_lines(top, plot_sqp.GID_STEP_LENGTH)
        self.assertEqual(len(step_lines), 2)  # variable and fixed
        for line in step_lines:
            self.assertEqual(len(line.get_xdata()), STEPS)
            for a, b in zip(line.get_xdata(), expected_t):
                self.assertAlmostEqual(a, b, delta=EXACT)
            for a, b in zip(line.get_ydata(), expected_x):
                self.assertAlmostEqual(a, b, delta=EXACT)
        self.assertEqual(sorted(abs(l.get_ydata()[0]) for l in gid_lines(top, plot_sqp.GID_MAX_STEP)),
                         [STRIDE_L / 2] * 2)
        velocity = gid_lines(mid, plot_sqp.GID_VELOCITY)[0]
        self.assertEqual(list(velocity.get_ydata()), [s["com_vel"][0] for s in steps])
        caps = sorted(round(abs(l.get_ydata()[0]), 4) for l in gid_lines(mid, plot_sqp.GID_SPEED_CAP))
        self.assertEqual(caps, [0.4286, 0.4286, 0.4889, 0.4889])
        durations = gid_lines(bottom, plot_sqp.GID_DURATION)[0]
        # completed feet 1..STEPS-1 last N_S TAUS[k]
        self.assertEqual(len(durations.get_ydata()), STEPS - 1)
        for k, d in enumerate(durations.get_ydata(), start=1):
            self.assertAlmostEqual(d, N_S * TAUS[k], delta=1e-9)
        plt.close(fig)
        counts = plot_sqp.fig82_counts(plot_sqp.read_v3(path_v))
        self.assertAlmostEqual(counts["min_velocity_x"], min(s["com_vel"][0] for s in steps), delta=EXACT)
        self.assertAlmostEqual(counts["min_duration"], N_S * min(TAUS[1:STEPS]), delta=1e-9)
        shorter = sum(1 for k in range(1, STEPS) if TAUS[k] < 0.1 - 1e-9) / float(STEPS - 1)
        self.assertAlmostEqual(counts["shorter_than_nominal"], shorter, delta=1e-12)
        self.assertEqual(counts["min_tau"], min(TAUS))
        self.assertEqual(run("fig82", path_v, path_f, "-o", os.path.join(SCRATCH, "fig82.png")).returncode, 0)


class Fig83(unittest.TestCase):
    def test_footprints_snapshots_and_yaw(self):
        lines, feet = synthetic()
        path = write("turning.jsonl", lines)
        log = plot_sqp.read_v3(path)
        # a time between two lines of a foot walked with tau = 0.13 s: the nearer line
        k = TAUS.index(max(TAUS))
        a, b = lines[1 + k * N_S + 2], lines[1 + k * N_S + 3]
        between = a["t"] + 0.45 * (b["t"] - a["t"])
        times = [lines[10]["t"], lines[30]["t"], between]
        fig = plot_sqp.build_fig83(log, times)
        top = fig.axes[0]
        prints = [p for p in top.patches if p.get_gid() == plot_sqp.GID_FOOTPRINT and isinstance(p, Polygon)]
        self.assertEqual(len(prints), STEPS + 1)
        for poly, foot in zip(prints, feet):
            self.assertTrue(poly.get_fill())
            c, s = math.cos(foot["theta"]), math.sin(foot["theta"])
            # the test's own corners: (+-l/2, +-w/2) rotated by theta about the foot
            for (px, py), (u, v) in zip(poly.get_xy()[:4], [(-1, -1), (1, -1), (1, 1), (-1, 1)]):
                ex = foot["x"] + c * u * FOOT_LENGTH / 2 - s * v * FOOT_WIDTH / 2
                ey = foot["y"] + s * u * FOOT_LENGTH / 2 + c * v * FOOT_WIDTH / 2
                self.assertAlmostEqual(px, ex, delta=GEOMETRY)
                self.assertAlmostEqual(py, ey, delta=GEOMETRY)
        panels = [a for a in fig.axes if a.get_gid() == plot_run.GID_SNAPSHOT]
        self.assertEqual(len(panels), len(times))
        for ax, line in zip(panels, [lines[10], lines[30], a]):
            self.assertEqual(ax.get_title(), "t = %.1f s" % line["t"])
            robot = [p for p in ax.patches if p.get_gid() == plot_run.GID_ROBOT]
            self.assertEqual(len(robot), 1)
            self.assertEqual(tuple(robot[0].center), tuple(line["com"]))  # the line nearest to the time asked
            ground = [p for p in ax.patches if p.get_gid() == plot_run.GID_FOOT_GROUND]
            self.assertEqual(len(ground), 1)
        yaw = [l for a in fig.axes for l in gid_lines(a, plot_sqp.GID_YAW)][0]
        self.assertEqual(len(yaw.get_ydata()), len(lines) - 2)
        for a, s in zip(yaw.get_ydata(), lines[1:-1]):
            self.assertAlmostEqual(a, s["support"]["theta"] * 180.0 / math.pi, delta=1e-9)
        plt.close(fig)
        y = plot_sqp.yaw_counts(log)
        self.assertAlmostEqual(y["max_abs_yaw"], max(abs(v) for v in YAWS) * 180 / math.pi, delta=1e-9)
        self.assertEqual(y["turning_steps"], sum(1 for v in YAWS[1:] if v != 0))
        self.assertAlmostEqual(y["max_relative_yaw"], max(abs(b - a) for a, b in zip(YAWS[1:], YAWS[2:]))
                               * 180 / math.pi, delta=1e-9)
        self.assertEqual(run("fig83", path, "-o", os.path.join(SCRATCH, "fig83.png")).returncode, 0)
        bad = run("fig83", path, "-o", os.path.join(SCRATCH, "bad.png"), "--snapshots", "99")
        self.assertEqual(bad.returncode, 2, bad.stderr)
        self.assertIn("outside the run", bad.stderr)


class Cumulative(unittest.TestCase):
    def test_shares_and_per_problem_counts_are_the_logs(self):
        lines, _ = synthetic()
        path = write("sqp.jsonl", lines)
        fig = plot_sqp.build_cumulative([plot_sqp.read_v3(path)])
        cpu, fact, newton, per_problem = fig.axes[:4]
        problems = [s["sqp"] for s in lines[1:-1] if s["sqp"] is not None]
        n = len(problems)
        self.assertEqual(n, sum(1 for i in range(len(lines) - 2) if i % NO_PLAN_EVERY))

        def check(line, values, total):
            xs, ys = ecdf_points(values, total)
            self.assertEqual(list(line.get_xdata()), xs)
            for a, b in zip(line.get_ydata(), ys):
                self.assertAlmostEqual(a, 100 * b, delta=1e-9)

        by_label = {l.get_label(): l for ax in (cpu, fact, newton) for l in gid_lines(ax, plot_sqp.GID_CDF)}
        name = "synthetic, safe"
        check(by_label[name + ": QP solves"], [p["qp_ms"] for p in problems], n)
        check(by_label[name + ": whole SQP"], [p["total_ms"] for p in problems], n)
        check(by_label[name], [p["factorizations"] for p in problems], n)
        check(by_label[name + ": iterations to terminate"], [p["newton_iterations"] for p in problems], n)
        feasible = [p["first_feasible_iteration"] for p in problems if p["first_feasible_iteration"] > 0]
        first = by_label[name + ": first feasible iterate"]
        check(first, feasible, n)
        self.assertLess(first.get_ydata()[-1], 100.0)  # a problem never feasible
        fact_line = gid_lines(per_problem, plot_sqp.GID_FACTORIZATIONS)[0]
        bound_line = gid_lines(per_problem, plot_sqp.GID_LOWER_BOUND)[0]
        self.assertEqual(list(fact_line.get_xdata()), list(range(1, n + 1)))
        self.assertEqual(list(fact_line.get_ydata()), [p["factorizations"] for p in problems])
        self.assertEqual(list(bound_line.get_ydata()), [p["factorization_lower_bound"] for p in problems])
        plt.close(fig)
        c = plot_sqp.sqp_counts(plot_sqp.read_v3(path))
        self.assertEqual(c["problems"], n)
        self.assertAlmostEqual(c["feasible_within_1"], sum(1 for v in feasible if v == 1) / float(n))
        self.assertAlmostEqual(c["feasible_within_2"], sum(1 for v in feasible if v <= 2) / float(n))
        self.assertAlmostEqual(c["never_feasible"], (n - len(feasible)) / float(n))
        self.assertAlmostEqual(c["factorizations_at_most_1"],
                               sum(1 for p in problems if p["factorizations"] <= 1) / float(n))
        self.assertAlmostEqual(c["relaxed"], sum(1 for p in problems if p["relaxed"]) / float(n))
        self.assertEqual(c["max_newton_iterations"], max(p["newton_iterations"] for p in problems))
        later = [p["factorization_lower_bound"] for p in problems[plot_sqp.PERIODIC_FROM:]]
        self.assertGreater(len(later), 0)
        self.assertAlmostEqual(c["lower_bound_zero_periodic"], sum(1 for v in later if v == 0) / float(len(later)))
        two = run("cumulative", path, path, "-o", os.path.join(SCRATCH, "cumulative.png"))
        self.assertEqual(two.returncode, 0, two.stderr)


class BadLogs(unittest.TestCase):
    def refused(self, args, words):
        r = run(*args)
        self.assertEqual(r.returncode, 1, r.stdout + r.stderr)
        self.assertNotIn("Traceback", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)
        for w in words:
            self.assertIn(w, r.stderr)

    def test_version_2_is_refused(self):
        lines, _ = synthetic(version=2, timing=False)
        path = write("v2.jsonl", lines)
        out = os.path.join(SCRATCH, "x.png")
        for args in (["cumulative", path], ["fig83", path], ["fig82", path, path]):
            self.refused(args + ["-o", out], ["version 2", "version 3 needed"])
        self.assertFalse(os.path.exists(out))

    def test_no_sqp_statistics_is_refused(self):
        lines, _ = synthetic(with_sqp=False)
        path = write("nosqp.jsonl", lines)
        self.refused(["cumulative", path, "-o", os.path.join(SCRATCH, "x.png")], ["no step line has Safe SQP"])

    def test_an_sqp_without_a_field_is_refused(self):
        lines, _ = synthetic()
        del lines[3]["sqp"]["factorization_lower_bound"]
        path = write("partial.jsonl", lines)
        self.refused(["cumulative", path, "-o", os.path.join(SCRATCH, "x.png")],
                     ["factorization_lower_bound", "t = %g s" % lines[3]["t"]])

    def test_no_timing_in_the_header_is_refused(self):
        lines, _ = synthetic(timing=False)
        path = write("notiming.jsonl", lines)
        self.refused(["fig83", path, "-o", os.path.join(SCRATCH, "x.png")], ["timing"])


class Report(unittest.TestCase):
    def test_the_markdown_puts_the_thesis_beside_the_logs(self):
        root = os.path.join(SCRATCH, "reproduction")
        runs = os.path.join(root, "runs")
        os.makedirs(runs, exist_ok=True)
        lines, _ = synthetic()
        for name in ("fig82_variable", "fig82_fixed", "fig83", "walk_safe", "walk_line_search", "crowd_safe",
                     "crowd_line_search"):
            write(os.path.join(runs, name + ".jsonl"), lines)
        summary = {"runs": 20, "failure_rate": 0.25, "collision_rate": 0.2, "median_progress": -1.0,
                   "backward_rate": 0.5, "ci95": {"failure_rate": [0.11, 0.47], "median_progress": [-2.0, 0.5],
                                                  "backward_rate": [0.3, 0.7]}}
        for arm in ("variable", "fixed"):
            os.makedirs(os.path.join(root, "rates", "pooled", arm), exist_ok=True)
            with open(os.path.join(root, "rates", "pooled", arm, "summary.json"), "w") as f:
                # the SQP figures of summary.json are read by name, absent in the fixed arm
                json.dump(dict(summary, plan_tau_min=0.07, plan_tau_max=0.12, sqp_iterations_max=4, sqp_relaxed=3)
                          if arm == "variable" else summary, f)
        md = os.path.join(SCRATCH, "results_sqp.md")
        with open(md, "w") as f:
            f.write("old\n" + plot_sqp.TABLES_END + "\nkept text\n")
        r = run("report", root, md)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(md) as f:
            text = f.read()
        self.assertIn("kept text", text)
        self.assertNotIn("old\n", text)
        c = plot_sqp.sqp_counts(plot_sqp.read_v3(os.path.join(runs, "walk_safe.jsonl")))
        # figure 8.4's row: thesis 100, ours from the log
        self.assertIn("| feasible after 1 Newton iteration %% | 100 | %.0f |" % (100 * c["feasible_within_1"]), text)
        self.assertIn("| never feasible %% | - | %.0f |" % (100 * c["never_feasible"]), text)
        self.assertIn("-0.75 (people at -1.5)", text)
        self.assertIn("| variable (table 8.7) | 25 [11, 47] | 20 | -1.00 [-2.00, 0.50] | 50 [30, 70] | 0.070-0.120 "
                      "| 4 | 3 | 20 |", text)
        self.assertIn("| fixed | 25 [11, 47] | 20 | -1.00 [-2.00, 0.50] | 50 [30, 70] | - | - | - | 20 |", text)
        # the header's timing, as written
        self.assertIn("`fig83.jsonl`: N_s dtau = 80 ms, dtheta = 30 deg, tau in [0.06, 0.14] s (steps of 0.48-1.12 s), "
                      "sqp safe (warm start two_steps, tolerance 1e-06, at most 10 iterations)", text)
        # the tables' default cells are written with the thesis's values even when not run
        self.assertIn("| mitigation | 0.15 | 0.10 | 2 | - | - | - |", text)
        for fig in ("fig_8_2", "fig_8_3", "fig_8_4", "fig_8_5", "fig_8_6", "fig_8_7"):
            self.assertIn("figures/%s.png" % fig, text)

    def test_the_collisions_table_counts_every_seeds_runs(self):
        root = os.path.join(SCRATCH, "collisions")
        cell = "mitigation_dp0.15_dv0.10"
        # the robot's velocity towards the person at each collision, per arm and seed ("" = no collision)
        velocities = {"tables_fixed": {1: ["-0.30", "", "0.10"], 2: ["0.20"]},
                      "tables_8.9": {1: ["-0.50", "-0.44", ""], 2: ["", "0.05"]}}
        for arm, seeds in velocities.items():
            for seed, values in seeds.items():
                d = os.path.join(root, arm, "seed%d" % seed, cell)
                os.makedirs(d, exist_ok=True)
                with open(os.path.join(d, "runs.csv"), "w") as f:
                    f.write("index,outcome,collision_robot_velocity\n")
                    for i, v in enumerate(values):
                        f.write("%d,%s,%s\n" % (i, "collision" if v else "completed", v))
            pooled = os.path.join(root, arm, "pooled", cell)
            os.makedirs(pooled, exist_ok=True)
            with open(os.path.join(pooled, "summary.json"), "w") as f:
                json.dump({"runs": 5, "failure_rate": 0.6, "median_robot_collision_velocity": -0.1,
                           "median_progress": -1.0, "backward_rate": 0.4,
                           "ci95": {"median_robot_collision_velocity": [-0.3, 0.1]}}, f)
        text = "\n".join(plot_sqp.collisions_section(root))
        # fixed: 3 collisions, the most negative -0.30, none faster than the cap away; the box: 3, two of them
        self.assertIn("| mitigation | 0.15 | 0.10 | fixed | 3 | -0.10 [-0.30, 0.10] | -0.30 | 0 | -1.00 | 40 |", text)
        self.assertIn("| mitigation | 0.15 | 0.10 | table 8.9 | 3 | -0.10 [-0.30, 0.10] | -0.50 | 2 | -1.00 | 40 |",
                      text)
        # cells without outputs are left out
        self.assertNotIn("emergency_stop", text)


if __name__ == "__main__":
    SCRATCH = sys.argv[1]
    os.makedirs(SCRATCH, exist_ok=True)
    unittest.main(argv=[sys.argv[0]] + sys.argv[2:], verbosity=2)
