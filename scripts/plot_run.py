#!/usr/bin/python3
"""Plots a safewalk run log (JSON Lines): the walk from above (footsteps as
rectangles, CoM and CoP paths, people tracks, collisions, static obstacles
when an occupancy sidecar is available) and the speed against time.

    plot_run.py RUN.jsonl [-o walk.png] [--map-occupancy FILE.json]

Needs Debian's python3-matplotlib (sudo apt-get install python3-matplotlib)
and should run with /usr/bin/python3: a pyenv python3 does not see it.

Static obstacles: when the header names a map, a 2D occupancy grid is read
from --map-occupancy, else from RUN.jsonl.map.json (written by safewalk-sim
and safewalk-eval --replay next to the log), else from the map's path with
the extension .occupancy.json (relative to config/maps), and drawn from
above with the body cylinder (obstacle_radius) where the robot came closest
to it. Format (safewalk::obstacles::write_footprint_json,
safewalk-mapgen --occupancy):
{"resolution": m, "origin": [x, y] (lower-left corner), "width": nx,
 "height": ny, "data": [row-major, y rows from origin, 0 free / 1 occupied]}.
"""

import argparse
import json
import math
import os
import sys

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Circle, Polygon
except ImportError:
    sys.exit("plot_run.py: matplotlib is missing: sudo apt-get install python3-matplotlib "
             "(and run this script with /usr/bin/python3)")


def read_log(path):
    header, steps, events, summary = None, [], [], None
    with open(path) as f:
        for line in f:
            if not line.strip():
                continue
            obj = json.loads(line)
            kind = obj.get("type")
            if kind == "header":
                header = obj
            elif kind == "step":
                steps.append(obj)
            elif kind == "event":
                events.append(obj)
            elif kind == "summary":
                summary = obj
    if header is None or not steps:
        sys.exit("plot_run.py: %s is not a run log (no header or no step)" % path)
    return header, steps, events, summary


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
    return None


def foot_polygon(foot, length, width):
    c, s = math.cos(foot["theta"]), math.sin(foot["theta"])
    corners = [(-length / 2, -width / 2), (length / 2, -width / 2), (length / 2, width / 2), (-length / 2, width / 2)]
    return [(foot["x"] + c * x - s * y, foot["y"] + s * x + c * y) for x, y in corners]


def main():
    parser = argparse.ArgumentParser(description="plot a safewalk run log")
    parser.add_argument("log")
    parser.add_argument("-o", "--output", default=None, help="PNG file (default: LOG with .png)")
    parser.add_argument("--map-occupancy", default=None, help="2D occupancy JSON of the map")
    args = parser.parse_args()
    header, steps, events, summary = read_log(args.log)
    out = args.output or os.path.splitext(args.log)[0] + ".png"
    robot = header["robot"]
    l, w = robot["foot_length"], robot["foot_width"]

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(11, 9), gridspec_kw={"height_ratios": [3, 1.3]})

    occupancy = load_occupancy(header, args.log, args.map_occupancy)
    map_extent = None
    if occupancy is not None:
        res, (ox, oy) = occupancy["resolution"], occupancy["origin"]
        nx, ny, data = occupancy["width"], occupancy["height"], occupancy["data"]
        grid = [[data[j * nx + i] for i in range(nx)] for j in range(ny)]
        map_extent = (ox, ox + nx * res, oy, oy + ny * res)
        top.imshow(grid, origin="lower", extent=map_extent, cmap="Greys", vmin=0, vmax=1.2,
                   alpha=0.8, zorder=0, interpolation="nearest")
        top.plot([], [], "s", color="dimgray", ms=7, label="obstacles (%s)" % os.path.basename(header.get("map") or "map"))
    elif header.get("map"):
        print("plot_run: the log names map %s but no occupancy file was found (RUN.jsonl.map.json): "
              "obstacles not drawn" % header["map"], file=sys.stderr)

    # footsteps: each support foot once
    seen = []
    for s in steps:
        f = s["support"]
        key = (round(f["x"], 9), round(f["y"], 9), round(f["theta"], 9), f["side"])
        if key not in seen:
            seen.append(key)
            colour = "tab:blue" if f["side"] == "left" else "tab:red"
            top.add_patch(Polygon(foot_polygon(f, l, w), closed=True, fill=False, edgecolor=colour, lw=1.0))

    com = [s["com"] for s in steps]
    cop = [s["cop"] for s in steps]
    top.plot([c[0] for c in com], [c[1] for c in com], "-", color="black", lw=1.5, label="CoM")
    top.plot([c[0] for c in cop], [c[1] for c in cop], ".-", color="tab:orange", lw=0.6, ms=2.5, label="CoP")

    # people tracks
    tracks = {}
    for s in steps:
        for p in s.get("people", []):
            tracks.setdefault(p["id"], []).append((p["x"], p["y"], p.get("radius", robot["person_radius"])))
    for pid, track in tracks.items():
        top.plot([q[0] for q in track], [q[1] for q in track], "-", color="tab:gray", lw=0.6, alpha=0.7)
        x, y, r = track[-1]
        top.add_patch(Circle((x, y), r, fill=False, edgecolor="tab:gray", lw=0.6, alpha=0.7))
    last = steps[-1]
    top.add_patch(Circle(tuple(last["com"]), robot["robot_radius"], fill=False, edgecolor="black", lw=1.0, ls="--"))
    if map_extent is not None:
        # the body cylinder against the walls where the robot came closest
        measured = [(s["measured_obstacle_clearance"], s) for s in steps
                    if s.get("measured_obstacle_clearance") is not None]
        if measured:
            clearance, closest = min(measured, key=lambda m: m[0])
            top.add_patch(Circle(tuple(closest["com"]), header.get("obstacle_radius", robot["robot_radius"]),
                                 fill=False, edgecolor="tab:purple", lw=1.0, ls=":",
                                 label="closest to the map: %.3f m at t = %.1f s" % (clearance, closest["t"])))

    for e in events:
        if e["kind"] == "collision":
            s = next((s for s in steps if abs(s["t"] - e["t"]) < 1e-9), last)
            p = next((p for p in s.get("people", []) if p["id"] == e.get("person_id")), None)
            top.plot([s["com"][0]], [s["com"][1]], "x", color="red", ms=14, mew=3,
                     label="collision t = %.1f s" % e["t"])
            if p is not None:
                top.add_patch(Circle((p["x"], p["y"]), p.get("radius", robot["person_radius"]),
                                     fill=True, color="red", alpha=0.3))
        elif e["kind"] == "failure":
            s = next((s for s in steps if abs(s["t"] - e["t"]) < 1e-9), last)
            top.plot([s["com"][0]], [s["com"][1]], "*", color="purple", ms=14,
                     label="%s t = %.1f s" % (e.get("failure"), e["t"]))
        elif e["kind"] == "goal_reached":
            top.plot([e["com"][0]], [e["com"][1]], "o", color="green", ms=8, label="goal reached")

    top.set_aspect("equal")
    xs = [c[0] for c in com] + [p[0] for t in tracks.values() for p in t]
    ys = [c[1] for c in com] + [p[1] for t in tracks.values() for p in t]
    if map_extent is not None:
        xs += [map_extent[0] - 0.0, map_extent[1]]
        ys += [map_extent[2], map_extent[3]]
    top.set_xlim(min(xs) - 1.0, max(xs) + 1.0)
    top.set_ylim(min(ys) - 1.0, max(ys) + 1.0)
    top.set_xlabel("x [m]")
    top.set_ylabel("y [m]")
    title = "%s (%s)" % (header.get("scenario"), header.get("strategy"))
    if summary is not None:
        title += ": %s after %.1f s" % (summary.get("outcome"), summary.get("end_time", 0.0))
    top.set_title(title)
    top.legend(loc="upper right", fontsize=8)

    t = [s["t"] for s in steps]
    speed = [math.hypot(*s["com_vel"]) for s in steps]
    bottom.plot(t, speed, color="black", label="|c_dot|")
    bottom.plot(t, [s["com_vel"][0] for s in steps], color="tab:blue", lw=0.8, label="c_dot x")
    for g in header.get("goals", []):
        if g.get("mode") == "GOAL_VELOCITY":
            bottom.axhline(math.hypot(*g["velocity"]), color="green", ls="-.", lw=0.8, label="reference")
    for e in events:
        if e["kind"] == "alarm":
            bottom.axvline(e["t"], color="orange", ls=":", lw=1.0)
        if e["kind"] in ("collision", "failure"):
            bottom.axvline(e["t"], color="red", lw=1.0)
    bottom.set_xlabel("t [s]")
    bottom.set_ylabel("CoM speed [m/s]")
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="lower right", fontsize=8)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    print("plot_run: wrote %s" % out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
