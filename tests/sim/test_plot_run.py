#!/usr/bin/python3
"""Checks scripts/plot_run.py's figures against a run log: the drawn artists
(found by their gids) sit where the log's lines say.

    test_plot_run.py RUN.jsonl SCRATCH_DIR [unittest arguments]

Run by ctest through test_sim_plot (tests/sim/test_plot_run.cpp), which
logs a short walk first. Exit status 0 when every check passes.
"""

import copy
import json
import math
import os
import shutil
import subprocess
import sys
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SCRIPT = os.path.join(HERE, "..", "..", "scripts", "plot_run.py")
sys.path.insert(0, os.path.dirname(SCRIPT))

import plot_run  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, FancyArrow, Polygon  # noqa: E402
from matplotlib.text import Text  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402

LOG, SCRATCH = None, None
SNAPSHOTS = 3           # panels of the snapshot test
FRAME_EVERY = 4         # step lines per animation frame
EXACT = 1e-12           # m: drawn from the logged doubles, no arithmetic in between
GEOMETRY = 1e-9         # m / rad: recomputed from a rectangle's corners


def lines(path):
    with open(path) as f:
        return [json.loads(l) for l in f if l.strip()]


def by_gid(ax, gid, kind):
    found = [a for a in ax.patches if a.get_gid() == gid] + \
            [a for a in ax.lines if a.get_gid() == gid] + \
            [a for a in ax.texts if a.get_gid() == gid] + \
            [a for a in ax.collections if a.get_gid() == gid]
    return [a for a in found if isinstance(a, kind)]


def close(a, b, tol):
    return all(abs(x - y) <= tol for x, y in zip(a, b)) and len(a) == len(b)


def rectangle(poly):
    """centre, length, width, heading of a drawn foot rectangle, from its corners."""
    xy = poly.get_xy()[:4]
    cx, cy = sum(p[0] for p in xy) / 4.0, sum(p[1] for p in xy) / 4.0
    length = math.hypot(xy[1][0] - xy[0][0], xy[1][1] - xy[0][1])
    width = math.hypot(xy[2][0] - xy[1][0], xy[2][1] - xy[1][1])
    heading = math.atan2(xy[1][1] - xy[0][1], xy[1][0] - xy[0][0])
    return (cx, cy), length, width, heading


def angle_diff(a, b):
    return abs(math.atan2(math.sin(a - b), math.cos(a - b)))


class PlotRunTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.raw = lines(LOG)
        cls.header = cls.raw[0]
        cls.steps = [l for l in cls.raw if l["type"] == "step"]
        cls.log = plot_run.read_log(LOG)

    def tearDown(self):
        plt.close("all")

    def assert_foot(self, poly, foot):
        (cx, cy), length, width, heading = rectangle(poly)
        robot = self.header["robot"]
        self.assertTrue(close((cx, cy), (foot["x"], foot["y"]), GEOMETRY), (cx, cy, foot))
        self.assertAlmostEqual(length, robot["foot_length"], delta=GEOMETRY)
        self.assertAlmostEqual(width, robot["foot_width"], delta=GEOMETRY)
        self.assertLess(angle_diff(heading, foot["theta"]), GEOMETRY)

    def test_a_time_picks_the_nearest_step_line_whatever_each_period_lasts(self):
        # Periods of 0.15, 0.05 and 0.15 s (Safe SQP's tau* changes from plan
        # to plan): a time falls to the nearest period start, and up to half
        # the last period beyond the last line.
        steps = [dict(s, t=t, tau=tau) for s, t, tau in
                 zip(self.steps[:3], (1.0, 1.15, 1.2), (0.15, 0.05, 0.15))]
        log = plot_run.RunLog(LOG, self.header, steps, [], None)
        self.assertEqual(log.step_at(1.07)["t"], 1.0)
        self.assertEqual(log.step_at(1.08)["t"], 1.15)
        self.assertEqual(log.step_at(1.19)["t"], 1.2)
        self.assertEqual(log.step_at(1.27)["t"], 1.2)
        for outside in (1.0 - 0.08, 1.2 + 0.08):
            with self.assertRaisesRegex(plot_run.UsageError, "outside the run"):
                log.step_at(outside)

    def test_the_log_has_a_preview_to_draw(self):
        self.assertGreaterEqual(self.header["version"], 2)  # 2: the preview; 3 adds tau and sqp
        with_preview = [s for s in self.steps if len(s["plan_footsteps"]) > 1 and s["horizon"]]
        self.assertGreater(len(with_preview), len(self.steps) // 2)
        self.assertTrue(any(s["people"] for s in self.steps))

    def snapshot_steps(self):
        usable = [s for s in self.steps if s["people"] and len(s["plan_footsteps"]) > 1]
        self.assertGreaterEqual(len(usable), SNAPSHOTS)
        return [usable[(k + 1) * len(usable) // (SNAPSHOTS + 1)] for k in range(SNAPSHOTS)]

    def test_snapshots_draw_the_logged_instants(self):
        chosen = self.snapshot_steps()
        fig = plot_run.build_snapshots_figure(self.log, [s["t"] for s in chosen])
        panels = [ax for ax in fig.axes if ax.get_gid() == plot_run.GID_SNAPSHOT]
        self.assertEqual(len(panels), SNAPSHOTS)
        for ax in panels[1:]:  # shared axes
            self.assertEqual(ax.get_xlim(), panels[0].get_xlim())
            self.assertEqual(ax.get_ylim(), panels[0].get_ylim())
        robot = self.header["robot"]
        for ax, s in zip(panels, chosen):
            com = s["com"]
            body = by_gid(ax, plot_run.GID_ROBOT, Circle)
            self.assertEqual(len(body), 1)
            self.assertTrue(close(body[0].center, com, EXACT), (body[0].center, com))
            self.assertEqual(body[0].get_radius(), robot["robot_radius"])

            ground = by_gid(ax, plot_run.GID_FOOT_GROUND, Polygon)
            self.assertEqual(len(ground), 1)
            self.assertTrue(ground[0].get_fill())
            self.assert_foot(ground[0], s["support"])

            # the previewed steps: the plan's footsteps after the one the robot stands on
            sup = s["support"]
            at = [i for i, f in enumerate(s["plan_footsteps"])
                  if (f["x"], f["y"], f["theta"], f["side"]) == (sup["x"], sup["y"], sup["theta"], sup["side"])]
            self.assertEqual(len(at), 1, "the support foot is one of the plan's footsteps")
            expected = s["plan_footsteps"][at[0] + 1:]
            previews = by_gid(ax, plot_run.GID_FOOT_PREVIEW, Polygon)
            self.assertEqual(len(previews), len(expected))
            self.assertGreater(len(previews), 0)
            for poly, foot in zip(previews, expected):
                self.assertFalse(poly.get_fill())
                self.assert_foot(poly, foot)

            horizon = by_gid(ax, plot_run.GID_HORIZON, Line2D)
            self.assertEqual(len(horizon), 1)
            xy = horizon[0].get_xydata()
            self.assertEqual(len(xy), len(s["horizon"]))
            for drawn, logged in zip(xy, s["horizon"]):
                self.assertTrue(close(drawn, logged, EXACT))

            fov = by_gid(ax, plot_run.GID_FOV, Circle)
            self.assertEqual(len(fov), 1)
            self.assertTrue(close(fov[0].center, com, EXACT))
            self.assertEqual(fov[0].get_radius(), self.header["fov"])
            perception = by_gid(ax, plot_run.GID_PERCEPTION, Circle)
            self.assertEqual(len(perception), 1)
            self.assertEqual(perception[0].get_radius(), self.header["perception_range"])

            people = {str(p["id"]): p for p in s["people"]}
            labels = by_gid(ax, plot_run.GID_PERSON_LABEL, Text)
            self.assertEqual(sorted(t.get_text() for t in labels), sorted(people))
            for t in labels:
                p = people[t.get_text()]
                self.assertTrue(close(t.get_position(), (p["x"], p["y"]), EXACT))
            bodies = by_gid(ax, plot_run.GID_PERSON, Circle)
            self.assertEqual(len(bodies), len(people))
            for c, p in zip(bodies, s["people"]):
                self.assertTrue(close(c.center, (p["x"], p["y"]), EXACT))
                self.assertEqual(c.get_radius(), p["radius"] if p["radius"] > 0 else robot["person_radius"])
            arrows = by_gid(ax, plot_run.GID_PERSON_VELOCITY, FancyArrow)
            moving = [p for p in s["people"] if p["vx"] != 0 or p["vy"] != 0]
            self.assertEqual(len(arrows), len(moving))
            for a, p in zip(arrows, moving):
                # the arrow's tip is where the person is ARROW_SECONDS later, at constant velocity
                tip = (p["x"] + p["vx"] * plot_run.ARROW_SECONDS, p["y"] + p["vy"] * plot_run.ARROW_SECONDS)
                self.assertTrue(any(close(v, tip, GEOMETRY) for v in a.get_xy()), (tip, a.get_xy()))
            self.assertIn("t = %.1f s" % s["t"], ax.get_title())

    def test_walk_figure(self):
        fig = plot_run.build_walk_figure(self.log)
        top = fig.axes[0]
        fig.canvas.draw()
        self.assertTrue(any(ax.get_ylabel() == "t [s]" for ax in fig.axes[2:]), "a colour bar for t")
        track = by_gid(top, plot_run.GID_COM_TRACK, LineCollection)
        self.assertEqual(len(track), 1)
        segments = track[0].get_segments()
        self.assertEqual(len(segments), len(self.steps) - 1)
        self.assertTrue(close(segments[0][0], self.steps[0]["com"], EXACT))
        self.assertTrue(close(segments[-1][1], self.steps[-1]["com"], EXACT))
        colours = track[0].get_array()
        self.assertAlmostEqual(colours[0], 0.5 * (self.steps[0]["t"] + self.steps[1]["t"]), delta=1e-12)
        self.assertTrue(all(a < b for a, b in zip(colours, colours[1:])), "colour grows with t")

        # every person seen in the view is numbered at its last position in it
        (x0, x1), (y0, y1) = top.get_xlim(), top.get_ylim()
        for s in self.steps:
            self.assertTrue(x0 <= s["com"][0] <= x1 and y0 <= s["com"][1] <= y1, "the robot is in view")
        last, count = {}, {}
        for s in self.steps:
            for p in s["people"]:
                if x0 <= p["x"] <= x1 and y0 <= p["y"] <= y1:
                    last[str(p["id"])] = p
                    count[str(p["id"])] = count.get(str(p["id"]), 0) + 1
        self.assertGreater(len(last), 0)
        labels = by_gid(top, plot_run.GID_PERSON_LABEL, Text)
        self.assertEqual(sorted(t.get_text() for t in labels), sorted(last))
        for t in labels:
            p = last[t.get_text()]
            self.assertTrue(close(t.get_position(), (p["x"], p["y"]), EXACT))
        self.assertEqual(len(by_gid(top, plot_run.GID_PERSON_TRACK, LineCollection)),
                         sum(1 for n in count.values() if n > 1))

        start = by_gid(top, plot_run.GID_START, Line2D)
        self.assertEqual(len(start), 1)
        self.assertTrue(close(start[0].get_xydata()[0], self.steps[0]["com"], EXACT))
        goals = [g["position"] for g in self.header["goals"] if g["mode"] == "GOAL_POSITION"]
        self.assertGreater(len(goals), 0)
        drawn = [a.get_xydata()[0] for a in by_gid(top, plot_run.GID_GOAL, Line2D)]
        self.assertEqual(len(drawn), len(goals))
        for d, g in zip(drawn, goals):
            self.assertTrue(close(d, g, EXACT))

        supports = []
        for s in self.steps:
            f = s["support"]
            if (f["x"], f["y"], f["theta"], f["side"]) not in supports:
                supports.append((f["x"], f["y"], f["theta"], f["side"]))
        self.assertEqual(len(by_gid(top, plot_run.GID_FOOTSTEP, Polygon)), len(supports))

        # the legend is outside the data
        legend = top.get_legend()
        self.assertIsNotNone(legend)
        renderer = fig.canvas.get_renderer()
        self.assertFalse(legend.get_window_extent(renderer).overlaps(top.get_window_extent(renderer)))

    def test_a_collision_links_the_robot_and_the_person(self):
        log = copy.deepcopy(self.log)
        s = next(s for s in log.steps[len(log.steps) // 2:] if s["people"])
        p = s["people"][-1]
        log.events.append({"type": "event", "t": s["t"], "kind": "collision", "person_id": p["id"]})
        fig = plot_run.build_walk_figure(log)
        links = by_gid(fig.axes[0], plot_run.GID_COLLISION, Line2D)
        self.assertEqual(len(links), 1)
        xy = links[0].get_xydata()
        self.assertTrue(close(xy[0], s["com"], EXACT))
        self.assertTrue(close(xy[1], (p["x"], p["y"]), EXACT))

    def test_a_velocity_goal_is_an_arrow_from_where_it_is_given(self):
        log = copy.deepcopy(self.log)
        log.header["goals"] = [{"t": 0.0, "mode": "GOAL_VELOCITY", "velocity": [0.3, 0.1], "position": [0, 0],
                                "max_speed": 0.5}]
        fig = plot_run.build_walk_figure(log)
        top = fig.axes[0]
        self.assertEqual(by_gid(top, plot_run.GID_GOAL, Line2D), [])
        arrows = by_gid(top, plot_run.GID_GOAL_VELOCITY, FancyArrow)
        self.assertEqual(len(arrows), 1)
        c = self.steps[0]["com"]
        tip = (c[0] + 0.3 * plot_run.GOAL_ARROW_SECONDS, c[1] + 0.1 * plot_run.GOAL_ARROW_SECONDS)
        self.assertTrue(any(close(v, tip, GEOMETRY) for v in arrows[0].get_xy()))

    def test_gif_has_a_frame_every_k_steps(self):
        from PIL import Image
        out = os.path.join(SCRATCH, "walk.gif")
        frames = plot_run.write_animation(self.log, out, every=FRAME_EVERY)
        expected = (len(self.steps) + FRAME_EVERY - 1) // FRAME_EVERY
        self.assertEqual(frames, expected)
        with Image.open(out) as im:
            self.assertEqual(im.n_frames, expected)

    @unittest.skipUnless(shutil.which("ffmpeg") and shutil.which("ffprobe"), "ffmpeg is not installed")
    def test_mp4_has_a_frame_every_k_steps(self):
        out = os.path.join(SCRATCH, "walk.mp4")
        plot_run.write_animation(self.log, out, every=FRAME_EVERY)
        probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                                "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0", out],
                               capture_output=True, text=True)
        self.assertEqual(probe.returncode, 0, probe.stderr)
        self.assertEqual(int(probe.stdout.strip()), (len(self.steps) + FRAME_EVERY - 1) // FRAME_EVERY)

    def test_the_checker_refuses_a_wrong_preview(self):
        checker = os.path.join(HERE, "..", "..", "scripts", "check_runlog.py")
        k = next(i for i, l in enumerate(self.raw) if l["type"] == "step" and l.get("plan")
                 and len(l["plan_footsteps"]) > 2)

        def refused(change, message):
            edited = copy.deepcopy(self.raw)
            change(edited[k])
            path = os.path.join(SCRATCH, "preview-edited.jsonl")
            with open(path, "w") as f:
                for l in edited:
                    f.write(json.dumps(l) + "\n")
            r = subprocess.run([sys.executable, checker, path], capture_output=True, text=True)
            self.assertEqual(r.returncode, 1, (message, r.stdout, r.stderr))
            self.assertIn("preview: " + message, r.stderr)

        refused(lambda l: l["horizon"].pop(), "%d horizon points" % (len(self.raw[k]["horizon"]) - 1))
        refused(lambda l: l["horizon"][1].__setitem__(0, l["horizon"][1][0] + 0.01), "plan sample 1 is not")
        refused(lambda l: l["plan_footsteps"][2].__setitem__("side", l["plan_footsteps"][1]["side"]),
                "two %s plan footsteps in a row" % self.raw[k]["plan_footsteps"][1]["side"])
        refused(lambda l: l.__setitem__("plan_footsteps", []) or l.__setitem__("status", None) or
                l.__setitem__("plan_samples", 0), "a preview but no plan followed")

    def run_script(self, *args, env=None):
        return subprocess.run([sys.executable, SCRIPT, LOG] + list(args), capture_output=True, text=True, env=env)

    def test_command_line(self):
        out = os.path.join(SCRATCH, "cli-walk.png")
        snaps = os.path.join(SCRATCH, "cli-snapshots.pdf")
        t = self.snapshot_steps()[0]["t"]
        r = self.run_script("-o", out, "--snapshots", "%g,%g" % (t, t + 1.0), "--snapshots-output", snaps)
        self.assertEqual(r.returncode, 0, r.stderr)
        with open(out, "rb") as f:
            self.assertEqual(f.read(8), b"\x89PNG\r\n\x1a\n")
        with open(snaps, "rb") as f:
            self.assertEqual(f.read(5), b"%PDF-")

    def test_bad_usage_is_one_line_and_status_2(self):
        for args, message in ((["--snapshots", "1e6"], "t = 1e+06 s is outside the run"),
                              (["--snapshots", "one,two"], "--snapshots: expects times"),
                              (["--animate", os.path.join(SCRATCH, "x.avi")], "must end in .gif or .mp4"),
                              (["--animate", "x.gif", "--frame-every", "0"], "--frame-every: expects an integer")):
            never = os.path.join(SCRATCH, "never.png")
            r = self.run_script("-o", never, *args)
            self.assertEqual(r.returncode, 2, (args, r.stderr))
            self.assertIn(message, r.stderr)
            self.assertFalse(os.path.exists(never), args)

    def test_a_missing_writer_is_named(self):
        env = dict(os.environ, PATH=os.path.join(SCRATCH, "no-such-dir"))
        never = os.path.join(SCRATCH, "never.png")
        r = self.run_script("-o", never, "--animate", os.path.join(SCRATCH, "x.mp4"), env=env)
        self.assertEqual(r.returncode, 1, r.stderr)
        self.assertEqual(r.stderr.strip().count("\n"), 0, r.stderr)
        self.assertIn("apt-get install ffmpeg", r.stderr)
        self.assertFalse(os.path.exists(never))


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit("usage: test_plot_run.py RUN.jsonl SCRATCH_DIR [unittest arguments, e.g. a test's name]")
    LOG, SCRATCH = sys.argv[1], sys.argv[2]
    unittest.main(argv=[sys.argv[0], "-v"] + sys.argv[3:])
