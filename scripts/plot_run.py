#!/usr/bin/python3
"""Plots a safewalk run log (JSON Lines).

    plot_run.py RUN.jsonl [-o walk.png|walk.pdf] [--map-occupancy FILE.json]
                [--snapshots T1,T2,... [--snapshots-output FILE]]
                [--animate OUT.gif|OUT.mp4 [--frame-every K] [--fps F]]

The walk figure (-o, default RUN.png; the format follows the extension: png,
pdf, svg): from above, the footsteps (outlined, blue left / green right), the
CoM track coloured by time (colour bar t), the CoP, the track of each
person seen within WALK_PEOPLE_REACH of the robot's track coloured by time
with its id at its last position in the view, the start (square) and
goals (position goal: star; velocity goal: arrow of the velocity over
GOAL_ARROW_SECONDS), collisions (robot and person bodies, their centres linked,
the contact point marked), static obstacles; below, the CoM speed against
time with alarms and failures.

--snapshots: one panel per time, shared axes, in the style of the thesis's
figure 8.3 (N. Bohórquez Dorante, "Design of safe control laws for the
locomotion of biped robots", PhD thesis, Université Grenoble Alpes, 2018):
the robot's body circle (robot_radius) at the CoM, the support foot filled,
the followed plan's previewed footsteps outlined, its predicted CoM horizon,
the people (radius, id, velocity arrow over ARROW_SECONDS), the planner's
field of view D_fov and the perception range around the CoM.

--animate: the snapshot view at every K-th step line (matplotlib.animation;
.gif needs python3-pil, .mp4 needs ffmpeg).

The drawn artists carry gids (GID_*) so that a program can find them in the
figures build_walk_figure, build_snapshots_figure and build_animation return.

Needs Debian's python3-matplotlib (sudo apt-get install python3-matplotlib)
and should run with /usr/bin/python3: a pyenv python3 does not see it.

Static obstacles: when the header names a map, a 2D occupancy grid is read
from --map-occupancy, else from RUN.jsonl.map.json (written by safewalk-sim
and safewalk-eval --replay next to the log), else from the map's path with
the extension .occupancy.json (relative to config/maps), and drawn from
above; the walk figure adds the body cylinder (obstacle_radius) where the
robot came closest to it. Format (safewalk::obstacles::write_footprint_json,
safewalk-mapgen --occupancy):
{"resolution": m, "origin": [x, y] (lower-left corner), "width": nx,
 "height": ny, "data": [row-major, y rows from origin, 0 free / 1 occupied]}.

Exit status 0 done, 1 bad content (not a run log, a missing animation
writer), 2 bad usage.
"""

import argparse
import bisect
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.collections import LineCollection
    from matplotlib.colors import Normalize
    from matplotlib.patches import Circle, FancyArrow, Polygon
except ImportError:
    sys.exit("plot_run.py: matplotlib is missing: sudo apt-get install python3-matplotlib "
             "(and run this script with /usr/bin/python3)")

ARROW_SECONDS = 1.0        # s: a velocity arrow reaches where its owner is after this time
GOAL_ARROW_SECONDS = 3.0   # s: the same for a velocity goal's arrow (longer: it starts under the footsteps)
ARROW_HEAD = 0.12          # m: the longest arrow head (at most half the arrow)
ARROW_HEAD_WIDTH = 1.2     # an arrow head's width / its length
SNAPSHOT_REACH = 2.5       # m: the snapshots' view extends this far around the CoMs, horizons and previewed steps
WALK_MARGIN = 1.0          # m: around the robot's track, the goals and the map in the walk figure
WALK_PEOPLE_REACH = 4.0    # m: the walk figure shows the people's tracks this far around the robot's track
WALK_WIDTH = 8.5           # in: the walk figure
WALK_VIEW_HEIGHT = (2.5, 7.0)  # in: the walk view's height range (it follows the data's aspect)
SPEED_HEIGHT = 2.3         # in: the speed panel
SNAPSHOT_COLUMNS = 2       # panels per row of the snapshots figure
PANEL_WIDTH = 5.2          # in: one snapshot panel (its height follows the view's aspect)
PANEL_AXES = 0.85          # the share of a panel's width its axes take (the rest: tick labels)
DPI = 200                  # raster outputs
ANIMATION_WIDTH = 9.0      # in: an animation frame
ANIMATION_AXES = 0.68      # the share of a frame's width its axes take (the rest: the legend)
ANIMATION_MIN_HEIGHT = 3.0  # in
TIME_CMAP = "viridis"      # the tracks' colour against t
SIDE_COLOUR = {"left": "tab:blue", "right": "tab:green"}
PERSON_COLOUR = "tab:red"
HORIZON_COLOUR = "tab:purple"
TIME_MATCH = 0.5           # share of a period: a time this close beyond the first or last step line is in the run

# gids of the drawn artists (what the tests look up)
GID_ROBOT = "robot"                  # Circle: the body (robot_radius) at the CoM
GID_FOOT_GROUND = "foot_ground"      # Polygon, filled: the support foot
GID_FOOT_PREVIEW = "foot_preview"    # Polygon, outlined: a previewed footstep of the plan
GID_FOOTSTEP = "footstep"            # Polygon, outlined: a footstep of the walk
GID_HORIZON = "horizon"              # Line2D: the predicted CoM horizon
GID_PERSON = "person"                # Circle: a person's body
GID_PERSON_LABEL = "person_label"    # Text: a person's id
GID_PERSON_VELOCITY = "person_velocity"  # FancyArrow: a person's velocity over ARROW_SECONDS
GID_FOV = "fov"                      # Circle: D_fov around the CoM
GID_PERCEPTION = "perception"        # Circle: the perception range around the CoM
GID_COM_TRACK = "com_track"          # LineCollection: the CoM, coloured by t
GID_PERSON_TRACK = "person_track"    # LineCollection: a person, coloured by t
GID_START = "start"                  # Line2D marker: the first CoM
GID_GOAL = "goal"                    # Line2D marker: a position goal
GID_GOAL_VELOCITY = "goal_velocity"  # FancyArrow: a velocity goal from the start
GID_COLLISION = "collision"          # Line2D: the robot's and the person's centres at a collision
GID_SNAPSHOT = "snapshot"            # Axes: one snapshot panel


class LogError(Exception):
    """Bad content: the file is not a usable run log."""


class UsageError(Exception):
    """Bad usage: an option's value does not fit the log."""


class RunLog:
    def __init__(self, path, header, steps, events, summary):
        self.path, self.header, self.steps, self.events, self.summary = path, header, steps, events, summary
        self.robot = header["robot"]
        self.tau = float(header["tau"])
        self.step_times = [s["t"] for s in steps]

    def step_tau(self, s):
        """A step line's own period (run logs of version 3 carry it when a plan
        was followed; else the header's)."""
        tau = s.get("tau")
        return float(tau) if tau is not None else self.tau

    def step_at(self, t):
        """The step line nearest to time t. The lines are the periods' starts,
        spaced by each period's own tau: t must lie within TIME_MATCH of the
        first line's period before it or of the last line's period after it."""
        first, last = self.steps[0], self.steps[-1]
        if not first["t"] - TIME_MATCH * self.step_tau(first) <= t <= last["t"] + TIME_MATCH * self.step_tau(last):
            raise UsageError("t = %g s is outside the run [%g, %g] s" % (t, first["t"], last["t"]))
        k = bisect.bisect_left(self.step_times, t)
        near = [self.steps[i] for i in (k - 1, k) if 0 <= i < len(self.steps)]
        return min(near, key=lambda s: abs(s["t"] - t))

    def person_radius(self, p):
        r = p.get("radius", 0.0)
        return r if r > 0 else self.robot["person_radius"]


def read_log(path):
    header, steps, events, summary = None, [], [], None
    try:
        with open(path) as f:
            for lineno, line in enumerate(f, 1):
                if not line.strip():
                    continue
                try:
                    obj = json.loads(line)
                except ValueError as e:
                    raise LogError("%s:%d: not JSON (%s)" % (path, lineno, e))
                kind = obj.get("type")
                if kind == "header":
                    header = obj
                elif kind == "step":
                    steps.append(obj)
                elif kind == "event":
                    events.append(obj)
                elif kind == "summary":
                    summary = obj
    except OSError as e:
        raise LogError("%s: cannot read (%s)" % (path, e.strerror))
    if header is None or not steps:
        raise LogError("%s is not a run log (no header or no step)" % path)
    return RunLog(path, header, steps, events, summary)


def load_occupancy(header, log_path, explicit):
    """The hook for static obstacles: returns the occupancy dict or None."""
    candidates = []
    if explicit:
        candidates.append(explicit)
    if header.get("map"):
        candidates.append(log_path + ".map.json")
        base = os.path.splitext(header["map"])[0] + ".occupancy.json"
        candidates.append(base)
        here = os.path.dirname(os.path.abspath(__file__))
        candidates.append(os.path.join(here, "..", "config", "maps", base))
    for c in candidates:
        if os.path.isfile(c):
            with open(c) as f:
                return json.load(f)
    if header.get("map"):
        print("plot_run: the log names map %s but no occupancy file was found (RUN.jsonl.map.json): "
              "obstacles not drawn" % header["map"], file=sys.stderr)
    return None


def foot_polygon(foot, length, width):
    """The corners of a foot rectangle (length along theta) in the world frame."""
    c, s = math.cos(foot["theta"]), math.sin(foot["theta"])
    corners = [(-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, width / 2), (-length / 2, width / 2)]
    return [(foot["x"] + c * x - s * y, foot["y"] + s * x + c * y) for x, y in corners]


def same_foot(a, b, tol=1e-9):
    return (a["side"] == b["side"] and abs(a["x"] - b["x"]) <= tol and abs(a["y"] - b["y"]) <= tol
            and abs(a["theta"] - b["theta"]) <= tol)


def previewed_footsteps(step):
    """The followed plan's footsteps after the support foot (the support's
    match in plan_footsteps; those starting later when none matches)."""
    feet = step.get("plan_footsteps") or []
    support = step["support"]
    here = [i for i, f in enumerate(feet) if same_foot(f, support)]
    if here:
        return feet[here[0] + 1:]
    return [f for f in feet if f["start_time"] > support["start_time"] + 1e-9]


def draw_map(ax, occupancy, label=True):
    """Draws the occupancy grid; returns its extent (x0, x1, y0, y1) or None."""
    if occupancy is None:
        return None
    res, (ox, oy) = occupancy["resolution"], occupancy["origin"]
    nx, ny, data = occupancy["width"], occupancy["height"], occupancy["data"]
    grid = [[data[j * nx + i] for i in range(nx)] for j in range(ny)]
    extent = (ox, ox + nx * res, oy, oy + ny * res)
    ax.imshow(grid, origin="lower", extent=extent, cmap="Greys", vmin=0, vmax=1.2,
              alpha=0.8, zorder=0, interpolation="nearest")
    if label:
        ax.plot([], [], "s", color="dimgray", ms=7, label="obstacles")
    return extent


def velocity_arrow(x, y, vx, vy, colour, gid, width=0.03, seconds=ARROW_SECONDS):
    """A FancyArrow from (x, y) to (x, y) + seconds (vx, vy), tip included."""
    dx, dy = vx * seconds, vy * seconds
    length = math.hypot(dx, dy)
    head = min(ARROW_HEAD, 0.5 * length)
    arrow = FancyArrow(x, y, dx, dy, width=width, head_width=ARROW_HEAD_WIDTH * head,
                       head_length=head, length_includes_head=True, color=colour, lw=0, zorder=4)
    arrow.set_gid(gid)
    return arrow


def style_axes(ax):
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, alpha=0.25, lw=0.5)


def publication_style():
    plt.rcParams.update({"font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
                         "xtick.labelsize": 8, "ytick.labelsize": 8, "savefig.dpi": DPI,
                         "savefig.bbox": "tight"})


# ---- the walk figure ------------------------------------------------------------

def time_coloured(points, times, norm, gid, lw):
    segments = [[points[i], points[i + 1]] for i in range(len(points) - 1)]
    lc = LineCollection(segments, cmap=TIME_CMAP, norm=norm, lw=lw, zorder=3)
    lc.set_array([0.5 * (times[i] + times[i + 1]) for i in range(len(points) - 1)])
    lc.set_gid(gid)
    return lc


def people_tracks(log, view=None):
    """{id: [(t, person)]} in the order of the log; with view ((x0, x1), (y0, y1)):
    only the positions inside it (people never inside are left out)."""
    tracks = {}
    for s in log.steps:
        for p in s.get("people", []):
            if view is None or (view[0][0] <= p["x"] <= view[0][1] and view[1][0] <= p["y"] <= view[1][1]):
                tracks.setdefault(p["id"], []).append((s["t"], p))
    return tracks


def walk_view(log, map_extent):
    """The walk figure's limits: the robot's track, the position goals and the
    map with WALK_MARGIN, the people within WALK_PEOPLE_REACH of the track."""
    xs = [s["com"][0] for s in log.steps]
    ys = [s["com"][1] for s in log.steps]
    goals = [g["position"] for g in log.header.get("goals", []) if g.get("mode") == "GOAL_POSITION"]
    reach = ((min(xs) - WALK_PEOPLE_REACH, max(xs) + WALK_PEOPLE_REACH),
             (min(ys) - WALK_PEOPLE_REACH, max(ys) + WALK_PEOPLE_REACH))
    near = [p for tr in people_tracks(log, reach).values() for _, p in tr]
    xs += [g[0] for g in goals] + [p["x"] for p in near]
    ys += [g[1] for g in goals] + [p["y"] for p in near]
    if map_extent is not None:
        xs += [map_extent[0], map_extent[1]]
        ys += [map_extent[2], map_extent[3]]
    return (min(xs) - WALK_MARGIN, max(xs) + WALK_MARGIN), (min(ys) - WALK_MARGIN, max(ys) + WALK_MARGIN)


def draw_goals(ax, log):
    start = log.steps[0]["com"]
    ax.plot([start[0]], [start[1]], "s", color="black", mfc="white", ms=7, mew=1.2, zorder=6,
            label="start", gid=GID_START)
    labelled = set()
    for g in log.header.get("goals", []):
        if g.get("mode") == "GOAL_POSITION":
            x, y = g["position"]
            ax.plot([x], [y], "*", color="gold", mec="black", ms=13, zorder=6, gid=GID_GOAL,
                    label=None if "pos" in labelled else "goal")
            labelled.add("pos")
        elif g.get("mode") == "GOAL_VELOCITY":
            vx, vy = g["velocity"]
            if vx == 0 and vy == 0:
                continue
            s = log.step_at(g["t"]) if g["t"] <= log.steps[-1]["t"] else log.steps[-1]
            arrow = velocity_arrow(s["com"][0], s["com"][1], vx, vy, "goldenrod", GID_GOAL_VELOCITY, width=0.05,
                                   seconds=GOAL_ARROW_SECONDS)
            arrow.set_label(None if "vel" in labelled else "reference velocity (over %g s)" % GOAL_ARROW_SECONDS)
            ax.add_patch(arrow)
            labelled.add("vel")


def draw_collision(ax, log, event, first):
    s = next((s for s in log.steps if abs(s["t"] - event["t"]) < 1e-9), log.steps[-1])
    p = next((p for p in s.get("people", []) if p["id"] == event.get("person_id")), None)
    c = s["com"]
    R = log.robot["robot_radius"]
    ax.add_patch(Circle(tuple(c), R, fill=False, edgecolor="red", lw=1.2, zorder=7))
    if p is None:
        ax.plot([c[0]], [c[1]], "x", color="red", ms=10, mew=2.5, zorder=8,
                label="collision" if first else None)
        return
    r = log.person_radius(p)
    ax.add_patch(Circle((p["x"], p["y"]), r, fill=True, color="red", alpha=0.3, zorder=7))
    ax.plot([c[0], p["x"]], [c[1], p["y"]], "-", color="red", lw=1.2, zorder=8, gid=GID_COLLISION)
    d = math.hypot(p["x"] - c[0], p["y"] - c[1])
    k = R / d if d > 0 else 0.0
    ax.plot([c[0] + k * (p["x"] - c[0])], [c[1] + k * (p["y"] - c[1])], "x", color="red", ms=10, mew=2.5,
            zorder=8, label=("collision (person %s, t = %.1f s)" % (p["id"], event["t"])) if first else None)


def build_walk_figure(log, occupancy=None):
    """The walk from above and the CoM speed; returns the figure."""
    publication_style()
    robot = log.robot
    l, w = robot["foot_length"], robot["foot_width"]
    map_extent = None
    if occupancy is not None:
        res, (ox, oy) = occupancy["resolution"], occupancy["origin"]
        map_extent = (ox, ox + occupancy["width"] * res, oy, oy + occupancy["height"] * res)
    view = walk_view(log, map_extent)
    aspect = (view[1][1] - view[1][0]) / (view[0][1] - view[0][0])
    height = min(max(0.8 * WALK_WIDTH * aspect, WALK_VIEW_HEIGHT[0]), WALK_VIEW_HEIGHT[1])
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(WALK_WIDTH, height + SPEED_HEIGHT + 1.2),
                                      gridspec_kw={"height_ratios": [height + 1.0, SPEED_HEIGHT]},
                                      constrained_layout=True)
    draw_map(top, occupancy)

    # footsteps: each support foot once
    seen = []
    for s in log.steps:
        f = s["support"]
        key = (round(f["x"], 9), round(f["y"], 9), round(f["theta"], 9), f["side"])
        if key not in seen:
            seen.append(key)
            poly = Polygon(foot_polygon(f, l, w), closed=True, fill=False, edgecolor=SIDE_COLOUR[f["side"]],
                           lw=0.8, zorder=2, gid=GID_FOOTSTEP)
            top.add_patch(poly)
    for side in ("left", "right"):
        top.plot([], [], "s", mfc="none", mec=SIDE_COLOUR[side], ms=7, label="%s footsteps" % side)

    times = [s["t"] for s in log.steps]
    norm = Normalize(vmin=times[0], vmax=max(times[-1], times[0] + log.tau))
    com = [tuple(s["com"]) for s in log.steps]
    cop = [tuple(s["cop"]) for s in log.steps]
    top.plot([c[0] for c in cop], [c[1] for c in cop], "-", color="tab:orange", lw=0.5, alpha=0.8,
             zorder=2, label="CoP")
    track = time_coloured(com, times, norm, GID_COM_TRACK, 2.0)
    top.add_collection(track)
    top.plot([], [], "-", color=plt.get_cmap(TIME_CMAP)(0.6), lw=2.0, label="CoM (colour: t)")

    tracks = people_tracks(log, view)
    for pid, tr in tracks.items():
        pts = [(p["x"], p["y"]) for _, p in tr]
        if len(pts) > 1:
            top.add_collection(time_coloured(pts, [t for t, _ in tr], norm, GID_PERSON_TRACK, 0.9))
        t_last, p = tr[-1]
        top.add_patch(Circle(pts[-1], log.person_radius(p), fill=False, edgecolor=PERSON_COLOUR, lw=0.8,
                             zorder=4, gid=GID_PERSON))
        top.text(pts[-1][0], pts[-1][1], str(pid), ha="center", va="center", fontsize=7, color=PERSON_COLOUR,
                 zorder=5, gid=GID_PERSON_LABEL)
        top.plot([pts[0][0]], [pts[0][1]], ".", color=PERSON_COLOUR, ms=3, zorder=4)
    if tracks:
        top.plot([], [], "o", mfc="none", mec=PERSON_COLOUR, ms=7, label="person at its last position (id)")
    last = log.steps[-1]
    top.add_patch(Circle(tuple(last["com"]), robot["robot_radius"], fill=False, edgecolor="black", lw=1.0,
                         ls="--", zorder=5, label="robot body at the end"))
    draw_goals(top, log)

    if map_extent is not None:
        # the body cylinder against the walls where the robot came closest
        measured = [(s["measured_obstacle_clearance"], s) for s in log.steps
                    if s.get("measured_obstacle_clearance") is not None]
        if measured:
            clearance, closest = min(measured, key=lambda m: m[0])
            top.add_patch(Circle(tuple(closest["com"]), log.header.get("obstacle_radius", robot["robot_radius"]),
                                 fill=False, edgecolor="tab:brown", lw=1.0, ls=":", zorder=5,
                                 label="closest to the map: %.3f m at t = %.1f s" % (clearance, closest["t"])))

    collisions = 0
    for e in log.events:
        if e["kind"] == "collision":
            draw_collision(top, log, e, collisions == 0)
            collisions += 1
        elif e["kind"] == "failure":
            s = next((s for s in log.steps if abs(s["t"] - e["t"]) < 1e-9), last)
            top.plot([s["com"][0]], [s["com"][1]], "P", color="purple", ms=10, zorder=8,
                     label="%s t = %.1f s" % (e.get("failure"), e["t"]))
        elif e["kind"] == "goal_reached":
            top.plot([e["com"][0]], [e["com"][1]], "o", color="green", ms=7, mfc="none", mew=1.5, zorder=7,
                     label="goal reached t = %.1f s" % e["t"])

    top.set_xlim(*view[0])
    top.set_ylim(*view[1])
    style_axes(top)
    title = "%s (%s)" % (log.header.get("scenario"), log.header.get("strategy"))
    if log.summary is not None:
        title += ": %s after %.1f s" % (log.summary.get("outcome"), log.summary.get("end_time", 0.0))
    top.set_title(title)
    bar = fig.colorbar(track, ax=top, location="right", shrink=0.8, pad=0.01)
    bar.set_label("t [s]")
    top.legend(loc="upper center", bbox_to_anchor=(0.5, -0.09), ncol=3, frameon=False)

    speed = [math.hypot(*s["com_vel"]) for s in log.steps]
    bottom.plot(times, speed, color="black", label="|c_dot|")
    bottom.plot(times, [s["com_vel"][0] for s in log.steps], color="tab:blue", lw=0.8, label="c_dot x")
    for g in log.header.get("goals", []):
        if g.get("mode") == "GOAL_VELOCITY":
            bottom.axhline(math.hypot(*g["velocity"]), color="goldenrod", ls="-.", lw=0.8, label="reference")
    alarms = 0
    for e in log.events:
        if e["kind"] == "alarm":
            bottom.axvline(e["t"], color="orange", ls=":", lw=1.0, label=None if alarms else "alarm")
            alarms += 1
        if e["kind"] in ("collision", "failure"):
            bottom.axvline(e["t"], color="red", lw=1.0, label=e["kind"])
    bottom.set_xlim(times[0], times[-1])
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("CoM speed [m/s]")
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
    return fig


# ---- snapshots ------------------------------------------------------------------

def draw_snapshot(ax, log, step, occupancy=None, legend=False):
    """One instant in the style of figure 8.3 on `ax`."""
    robot = log.robot
    l, w = robot["foot_length"], robot["foot_width"]
    com = tuple(step["com"])
    draw_map(ax, occupancy, label=legend)
    fov = log.header.get("fov")
    if fov:
        ax.add_patch(Circle(com, fov, fill=False, edgecolor="gray", lw=0.8, ls=":", zorder=1, gid=GID_FOV,
                            label="field of view D_fov" if legend else None))
    perception = log.header.get("perception_range")
    if perception:
        ax.add_patch(Circle(com, perception, fill=False, edgecolor="gray", lw=0.8, ls="--", zorder=1,
                            gid=GID_PERCEPTION, label="perception range" if legend else None))
    sup = step["support"]
    ax.add_patch(Polygon(foot_polygon(sup, l, w), closed=True, fill=True, facecolor=SIDE_COLOUR[sup["side"]],
                         edgecolor="black", lw=0.6, alpha=0.85, zorder=3, gid=GID_FOOT_GROUND,
                         label="foot on the ground" if legend else None))
    for i, f in enumerate(previewed_footsteps(step)):
        ax.add_patch(Polygon(foot_polygon(f, l, w), closed=True, fill=False, edgecolor=SIDE_COLOUR[f["side"]],
                             lw=0.9, zorder=3, gid=GID_FOOT_PREVIEW,
                             label="previewed steps" if legend and i == 0 else None))
    horizon = step.get("horizon") or []
    if horizon:
        ax.plot([h[0] for h in horizon], [h[1] for h in horizon], ".-", color=HORIZON_COLOUR, lw=1.0, ms=2.5,
                zorder=5, gid=GID_HORIZON, label="predicted CoM" if legend else None)
    ax.add_patch(Circle(com, robot["robot_radius"], fill=False, edgecolor="black", lw=1.4, zorder=6,
                        gid=GID_ROBOT, label="robot body" if legend else None))
    ax.plot([com[0]], [com[1]], "+", color="black", ms=6, zorder=6)
    for i, p in enumerate(step.get("people", [])):
        centre = (p["x"], p["y"])
        ax.add_patch(Circle(centre, log.person_radius(p), fill=True, facecolor=PERSON_COLOUR, alpha=0.25,
                            edgecolor=PERSON_COLOUR, lw=0.8, zorder=4, gid=GID_PERSON,
                            label="people (id, velocity over %g s)" % ARROW_SECONDS if legend and i == 0 else None))
        ax.text(centre[0], centre[1], str(p["id"]), ha="center", va="center", fontsize=7, color="black",
                zorder=7, gid=GID_PERSON_LABEL, clip_on=True)
        if p["vx"] != 0 or p["vy"] != 0:
            ax.add_patch(velocity_arrow(centre[0], centre[1], p["vx"], p["vy"], PERSON_COLOUR, GID_PERSON_VELOCITY))
    ax.set_title("t = %.1f s" % step["t"])


def snapshot_limits(log, steps):
    """Shared axes: the CoMs, horizons and previewed steps of `steps`, SNAPSHOT_REACH around them."""
    reach = SNAPSHOT_REACH
    xs, ys = [], []
    for s in steps:
        pts = [s["com"]] + list(s.get("horizon") or []) + [(f["x"], f["y"]) for f in previewed_footsteps(s)]
        xs += [p[0] for p in pts]
        ys += [p[1] for p in pts]
    return (min(xs) - reach, max(xs) + reach), (min(ys) - reach, max(ys) + reach)


def build_snapshots_figure(log, times, occupancy=None):
    """One panel per time in `times` (shared axes); returns the figure. The
    panels are the axes with gid GID_SNAPSHOT, in the order of `times`."""
    publication_style()
    steps = [log.step_at(t) for t in times]
    ncols = min(len(steps), SNAPSHOT_COLUMNS)
    nrows = int(math.ceil(len(steps) / float(ncols)))
    xlim, ylim = snapshot_limits(log, steps)
    panel_height = min(PANEL_AXES * PANEL_WIDTH * (ylim[1] - ylim[0]) / (xlim[1] - xlim[0]), PANEL_WIDTH)
    fig, axes = plt.subplots(nrows, ncols, sharex=True, sharey=True, squeeze=False, constrained_layout=True,
                             figsize=(PANEL_WIDTH * ncols, (panel_height + 0.5) * nrows + 0.8))
    for k, ax in enumerate(axes.flat):
        if k >= len(steps):
            ax.set_visible(False)
            continue
        draw_snapshot(ax, log, steps[k], occupancy, legend=(k == 0))
        ax.set_gid(GID_SNAPSHOT)
        style_axes(ax)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        if k % ncols:
            ax.set_ylabel("")
        if k < len(steps) - ncols:
            ax.set_xlabel("")
        else:  # no panel below: its own x tick labels
            ax.xaxis.set_tick_params(labelbottom=True)
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, 0.0), ncol=4, frameon=False)
    fig.suptitle("%s (%s)" % (log.header.get("scenario"), log.header.get("strategy")))
    return fig


# ---- animation ------------------------------------------------------------------

WRITERS = {".gif": ("pillow", "python3-pil"), ".mp4": ("ffmpeg", "ffmpeg")}


def animation_frames(log, every):
    return log.steps[::every]


def build_animation(log, every=1, fps=None, occupancy=None):
    """The snapshot view at every `every`-th step line, the CoM's track so far
    behind it; returns (figure, FuncAnimation, fps)."""
    publication_style()
    frames = animation_frames(log, every)
    fps = fps or 1.0 / (log.tau * every)
    xlim, ylim = snapshot_limits(log, log.steps)
    aspect = (ylim[1] - ylim[0]) / (xlim[1] - xlim[0])
    fig, ax = plt.subplots(figsize=(ANIMATION_WIDTH, max(ANIMATION_AXES * ANIMATION_WIDTH * aspect + 0.8,
                                                         ANIMATION_MIN_HEIGHT)), constrained_layout=True)
    com = [s["com"] for s in log.steps]

    def draw(k):
        ax.clear()
        s = frames[k]
        upto = log.steps.index(s) + 1
        ax.plot([c[0] for c in com[:upto]], [c[1] for c in com[:upto]], "-", color="black", lw=0.8, alpha=0.5,
                zorder=2)
        draw_snapshot(ax, log, s, occupancy, legend=True)
        style_axes(ax)
        ax.set_xlim(*xlim)
        ax.set_ylim(*ylim)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False)
        return []

    anim = animation.FuncAnimation(fig, draw, frames=len(frames), blit=False, repeat=False)
    return fig, anim, fps


def animation_writer(out):
    """matplotlib's writer name for out; raises UsageError for an extension
    other than .gif / .mp4, LogError when the writer is missing."""
    ext = os.path.splitext(out)[1].lower()
    if ext not in WRITERS:
        raise UsageError("--animate %s: the file must end in .gif or .mp4" % out)
    writer_name, package = WRITERS[ext]
    if not animation.writers.is_available(writer_name):
        raise LogError("--animate %s needs matplotlib's %s writer: sudo apt-get install %s"
                       % (out, writer_name, package))
    return writer_name


def write_animation(log, out, every=1, fps=None, occupancy=None):
    """Writes the animation to out (.gif or .mp4, see animation_writer);
    returns the number of frames."""
    writer_name = animation_writer(out)
    fig, anim, fps = build_animation(log, every, fps, occupancy)
    writer = animation.writers[writer_name](fps=fps)
    anim.save(out, writer=writer, dpi=100)
    plt.close(fig)
    return len(animation_frames(log, every))


# ---- command line ---------------------------------------------------------------

def parse_times(text):
    try:
        times = [float(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError("expects times in s separated by commas, got %r" % text)
    if not times:
        raise argparse.ArgumentTypeError("expects at least one time")
    return times


def positive_int(text):
    try:
        v = int(text)
    except ValueError:
        v = 0
    if v < 1:
        raise argparse.ArgumentTypeError("expects an integer >= 1, got %r" % text)
    return v


def positive_float(text):
    try:
        v = float(text)
    except ValueError:
        v = 0.0
    if not v > 0:
        raise argparse.ArgumentTypeError("expects a number > 0, got %r" % text)
    return v


def main(argv=None):
    parser = argparse.ArgumentParser(description="plot a safewalk run log")
    parser.add_argument("log")
    parser.add_argument("-o", "--output", default=None, help="walk figure (png/pdf/svg; default: LOG with .png)")
    parser.add_argument("--map-occupancy", default=None, help="2D occupancy JSON of the map")
    parser.add_argument("--snapshots", type=parse_times, default=None, metavar="T1,T2,...",
                        help="snapshot panels at these times (s)")
    parser.add_argument("--snapshots-output", default=None,
                        help="snapshots figure (default: LOG with -snapshots.png)")
    parser.add_argument("--animate", default=None, metavar="OUT.gif|OUT.mp4", help="write an animation")
    parser.add_argument("--frame-every", type=positive_int, default=1, metavar="K",
                        help="--animate: one frame every K step lines")
    parser.add_argument("--fps", type=positive_float, default=None,
                        help="--animate: frames per second (default: real time)")
    args = parser.parse_args(argv)
    try:
        log = read_log(args.log)
        base = os.path.splitext(args.log)[0]
        occupancy = load_occupancy(log.header, args.log, args.map_occupancy)
        if args.snapshots is not None:
            for t in args.snapshots:
                log.step_at(t)  # refuse a bad time before drawing anything
        if args.animate is not None:
            animation_writer(args.animate)  # a bad name or a missing writer before drawing anything
        out = args.output or base + ".png"
        fig = build_walk_figure(log, occupancy)
        fig.savefig(out)
        plt.close(fig)
        print("plot_run: wrote %s" % out)
        if args.snapshots is not None:
            snap = args.snapshots_output or base + "-snapshots.png"
            fig = build_snapshots_figure(log, args.snapshots, occupancy)
            fig.savefig(snap)
            plt.close(fig)
            print("plot_run: wrote %s (%d snapshots)" % (snap, len(args.snapshots)))
        if args.animate is not None:
            frames = write_animation(log, args.animate, args.frame_every, args.fps, occupancy)
            print("plot_run: wrote %s (%d frames)" % (args.animate, frames))
    except UsageError as e:
        print("plot_run.py: %s" % e, file=sys.stderr)
        return 2
    except LogError as e:
        print("plot_run.py: %s" % e, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
