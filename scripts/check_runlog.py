#!/usr/bin/python3
"""Independent checker of safewalk run logs (JSON Lines), from the thesis's
equations only (no safewalk code): stdlib Python 3.

    check_runlog.py RUN.jsonl [--tol-dynamics 1e-9] [--tol-constraint 1e-6]
                    [--map-occupancy FILE.json]

Checks, for every step line (the state at t and the jerk applied over
[t, t + tau], tau the followed plan's: the line's "tau" from version 3, the
header's before):
  cop         cop == com - com_acc / omega^2 (7.2b), omega = sqrt(g / c_z)
              from the header                              (tol-dynamics, m)
  dynamics    the next step's state == A x + B jerk (7.4a)-(7.5) per axis,
              with that period's tau, also when the support foot switches
                                                             (tol-dynamics, relative)
  time        t and seq advance by tau and 1
  duration    (version 3) every walking foot the robot steps off lasted, as
              planned, within [N_s tau_min, N_s tau_max] (header "timing",
              N_s samples_per_step); a foot the robot stood or settled on
              (at rest, or kept without a next footstep) is not a walking foot
  support     the foot stays put during a step (step_elapsed grows by tau); a
              switch happens when the step is over, alternates the feet,
              resets step_elapsed
  7.11a       the CoP is in the support foot rectangle, in the foot's frame
              (rotated by its theta)                         (tol-constraint, m)
  7.11b       the CoM is in the CoM region of the support, in its frame
                                                             (tol-constraint, m)
  7.11c       each new support foot is at the lateral gap w + d0 from the
              previous one, on the correct side, in the previous foot's frame
                                                             (tol-constraint, m)
  overlap     two consecutive feet (l x w boxes, each rotated by its theta)
              are disjoint                                   (tol-constraint, m)
  collision   |c - m| < D_robot + D_person is logged as a collision event at
              the first such step, with n.c_dot and -n.m_dot (n: robot->person)
  crowd       people move at constant velocity (assumption 6), unless the
              header names another crowd_model (docs/crowds.md: not checked)
  ending      the run ends at the first failure/collision; a violation of
              7.11a-c is only allowed at a step that logs it as a failure
  summary     states_sent / plans_received / outcome agree with the lines
  preview     the followed plan's preview (version 2): "horizon" has the
              plan's samples from sample_index on (plan_samples -
              sample_index points), the logged "plan" samples are its points
              1..n, "plan_footsteps" alternate the sides, the next footstep
              is the one after the support foot in them; [] without a plan
  plan        (version 3) every fresh plan's predicted samples against the
              constraints at the plan's tau and yaws: the logged samples'
              CoP (7.11a) and the horizon's CoM (7.11b) in the foot the plan
              puts each sample on (sample j at t + j tau: the footstep whose
              [start_time, start_time + duration) holds it), and its
              consecutive footsteps apart (7.11c, overlap)  (tol-constraint, m)
  obstacles   when the map's 2D occupancy is available (--map-occupancy, else
              RUN.jsonl.map.json next to the log): every CoM is at least
              obstacle_radius (header) from every occupied cell (squares of
              side resolution, from the data alone); closer is only allowed at
              a step that logs an obstacle_contact failure, whose clearance
              must be the one recomputed here; a logged
              measured_obstacle_clearance must equal the recomputed distance
              minus obstacle_radius                         (tol-constraint, m)
Exit status 0 when every check passes, 1 at the first violation (named on
stderr), 2 when the file cannot be read.
"""

import argparse
import json
import math
import os
import sys


SUPPORTED_VERSIONS = (1, 2, 3)  # the run log's header "version"s read here (2: the plan's preview;
                                # 3: the period's tau, the plan's sqp, the header's timing)
REST = 1e-3         # m/s, m/s^2: a CoM this still is at rest (the foot is not a walking foot)
TIME_EPS = 1e-9     # s: times built from periods of tau


class Violation(Exception):
    pass


def fail(lineno, t, check, message):
    where = "line %d" % lineno + ("" if t is None else " (t = %.3f s)" % t)
    raise Violation("%s: %s: %s" % (where, check, message))


def foot_frame(foot, point):
    """R(theta)^T (point - s), (7.11)."""
    c, s = math.cos(foot["theta"]), math.sin(foot["theta"])
    dx, dy = point[0] - foot["x"], point[1] - foot["y"]
    return (c * dx + s * dy, -s * dx + c * dy)


def box_margin(offset, lo, hi):
    return min(offset[0] - lo[0], hi[0] - offset[0], offset[1] - lo[1], hi[1] - offset[1])


def box_overlap(a, b, length, width):
    """Depth (m) by which the l x w boxes of feet a and b overlap along their
    best separating axis (separating axis theorem); <= 0 when disjoint."""
    axes = []
    for f in (a, b):
        c, s = math.cos(f["theta"]), math.sin(f["theta"])
        axes += [(c, s), (-s, c)]
    d = (b["x"] - a["x"], b["y"] - a["y"])
    depth = float("inf")
    for ax in axes:
        extent = 0.0
        for f in (a, b):
            c, s = math.cos(f["theta"]), math.sin(f["theta"])
            extent += length / 2 * abs(c * ax[0] + s * ax[1]) + width / 2 * abs(-s * ax[0] + c * ax[1])
        depth = min(depth, extent - abs(d[0] * ax[0] + d[1] * ax[1]))
    return depth


def placement_margin(previous, nxt, gap):
    """(7.11c): lateral offset of nxt in previous's frame beyond w + d0, on its side."""
    lateral = foot_frame(previous, (nxt["x"], nxt["y"]))[1]
    return (-gap - lateral) if previous["side"] == "left" else (lateral - gap)


def same_foot(a, b, tol=1e-9):
    return (a["side"] == b["side"] and abs(a["x"] - b["x"]) <= tol and abs(a["y"] - b["y"]) <= tol
            and abs(a["theta"] - b["theta"]) <= tol)


class Occupancy:
    """The map's xy footprint: cell (i, j) is the square [ox + i r, ox + (i+1) r] x [oy + j r, ...]."""

    def __init__(self, path):
        with open(path) as f:
            o = json.load(f)
        self.path = path
        self.res = float(o["resolution"])
        self.ox, self.oy = float(o["origin"][0]), float(o["origin"][1])
        self.nx, self.ny = int(o["width"]), int(o["height"])
        self.data = o["data"]
        if self.res <= 0 or self.nx < 0 or self.ny < 0 or len(self.data) != self.nx * self.ny:
            raise ValueError("%s: malformed occupancy (resolution %r, %d x %d, %d values)" %
                             (path, self.res, self.nx, self.ny, len(self.data)))
        self.cells = sum(1 for v in self.data if v)

    def cell_distance(self, i, j, x, y):
        x0, y0 = self.ox + i * self.res, self.oy + j * self.res
        dx = max(x0 - x, 0.0, x - (x0 + self.res))
        dy = max(y0 - y, 0.0, y - (y0 + self.res))
        return math.hypot(dx, dy)

    def nearest(self, x, y, cap):
        """Distance from (x, y) to the nearest occupied cell, searched ring by
        ring around the point's cell (a cell of ring k is >= (k - 1) res
        away); returns cap when none is closer than cap."""
        i0 = int(math.floor((x - self.ox) / self.res))
        j0 = int(math.floor((y - self.oy) / self.res))
        best = cap
        far = max(abs(i0) + self.nx, abs(j0) + self.ny) + 1
        k = 0
        while (k - 1) * self.res <= best and k <= far:
            for i in range(i0 - k, i0 + k + 1):
                if i < 0 or i >= self.nx:
                    continue
                for j in ((j0 - k, j0 + k) if 0 < k and i not in (i0 - k, i0 + k) else range(j0 - k, j0 + k + 1)):
                    if 0 <= j < self.ny and self.data[i + self.nx * j]:
                        d = self.cell_distance(i, j, x, y)
                        if d < best:
                            best = d
            k += 1
        return best


class Checker:
    def __init__(self, tol_dyn, tol_con, occupancy=None):
        self.tol_dyn = tol_dyn
        self.tol_con = tol_con
        self.header = None
        self.prev = None          # previous step line (dict) and its line number
        self.prev_lineno = 0
        self.pending = []         # (lineno, t, kind, message): violations awaiting their event
        self.events_at = {}       # t -> list of events at the current step
        self.steps = 0
        self.ended = None         # (lineno, kind) of the first failure/collision event
        self.collision_logged = False
        self.summary = None
        self.counts = {"requested": 0, "fresh": 0}
        self.outcome_events = {"collision": 0, "failure": 0}
        self.occupancy = occupancy
        self.obstacle_clearance = None   # the current step's recomputed clearance (m) or None
        self.min_obstacle_clearance = None
        self.plan_violation = None       # (lineno, t, check, message) of the last line's plan
        self.foot_rested = False         # the robot was at rest or kept its foot without a next one

    # ---- header ----
    def on_header(self, lineno, h):
        if h.get("version") not in SUPPORTED_VERSIONS:
            fail(lineno, None, "header", "unsupported version %r" % h.get("version"))
        r = h["robot"]
        self.tau = float(h["tau"])
        self.version = h.get("version")
        self.samples_per_step = int(h.get("samples_per_step", 8))
        timing = h.get("timing") or {}
        if self.version >= 3 and not timing:
            fail(lineno, None, "header", "a version 3 header without timing")
        self.tau_min = float(timing.get("tau_min", self.tau))
        self.tau_max = float(timing.get("tau_max", self.tau))
        self.inattentive = h.get("crowd_model", "inattentive") == "inattentive"
        g = float(r.get("gravity", 9.81))
        self.omega2 = g / float(r["com_height"])  # omega^2 of (7.3)
        self.l, self.w = float(r["foot_length"]), float(r["foot_width"])
        self.W, self.L = float(r["stride_W"]), float(r["stride_L"])
        self.d0 = float(r["d0"])
        self.D_robot, self.D_person = float(r["robot_radius"]), float(r["person_radius"])
        if self.occupancy is not None:
            radius = h.get("obstacle_radius")
            if radius is None or float(radius) <= 0:
                fail(lineno, None, "obstacles", "the header has no obstacle_radius > 0 (got %r)" % radius)
            self.R_obstacle = float(radius)
        self.header = h

    # ---- violations that need an event ----
    def expect_event(self, lineno, t, kind, message, check=None):
        self.pending.append((lineno, t, kind, message, check or kind_check(kind)))

    def settle_pending(self):
        for lineno, t, kind, message, check in self.pending:
            events = self.events_at.get(round(t, 9), [])
            if not any(e.get("kind") == "failure" and e.get("failure") == kind for e in events) and \
               not (kind == "collision" and any(e.get("kind") == "collision" for e in events)):
                fail(lineno, t, check, message + " and no %s event is logged" % kind)
        self.pending = []

    def raise_plan_violation(self):
        # A plan's violations come after the states' own (the states are what happened).
        if self.plan_violation is not None:
            fail(*self.plan_violation)

    # ---- one step ----
    def on_step(self, lineno, s):
        self.settle_pending()
        if self.ended is not None:
            fail(lineno, s["t"], "ending", "a step after the %s event of line %d" %
                 (self.ended[1], self.ended[0]))
        t = float(s["t"])
        com, vel, acc = s["com"], s["com_vel"], s["com_acc"]
        cop = s["cop"]
        sup = s["support"]
        if self.prev is not None:
            self.check_transition(lineno, self.prev, s)
        self.raise_plan_violation()
        # cop (7.2b)
        for i in range(2):
            expected = com[i] - acc[i] / self.omega2
            if abs(cop[i] - expected) > self.tol_dyn * max(1.0, abs(expected)):
                fail(lineno, t, "cop (7.2b)", "cop[%d] = %.12g but com - com_acc/omega^2 = %.12g" %
                     (i, cop[i], expected))
        # 7.11a: |dx| <= l/2, |dy| <= w/2
        m = box_margin(foot_frame(sup, cop), (-self.l / 2, -self.w / 2), (self.l / 2, self.w / 2))
        if m < -self.tol_con:
            self.expect_event(lineno, t, "cop_outside_support",
                              "the CoP is %.3g m outside the %s support foot (7.11a)" % (-m, sup["side"]))
        # 7.11b: lateral offset in [-W, 0] on a left foot, [0, W] on a right foot; |dx| <= L/2
        lo_y, hi_y = (-self.W, 0.0) if sup["side"] == "left" else (0.0, self.W)
        m = box_margin(foot_frame(sup, com), (-self.L / 2, lo_y), (self.L / 2, hi_y))
        if m < -self.tol_con:
            self.expect_event(lineno, t, "com_outside_region",
                              "the CoM is %.3g m outside its region (7.11b)" % -m)
        # collisions
        first = None
        for p in s.get("people", []):
            radius = p.get("radius", self.D_person)
            if radius <= 0:
                radius = self.D_person
            d = math.hypot(p["x"] - com[0], p["y"] - com[1])
            if d < self.D_robot + radius - 1e-9 and not self.collision_logged:
                if first is None or d - radius < first[1]:
                    first = (p, d - radius)
        if first is not None:
            self.expect_event(lineno, t, "collision", "person %s is within D_robot + D_person" % first[0]["id"])
        if self.occupancy is not None:
            self.check_obstacles(lineno, t, s, com)
        if self.header.get("version", 1) >= 2:
            self.check_preview(lineno, t, s)
        if self.version >= 3 and s.get("sqp") is not None:
            self.check_plan(lineno, t, s)
        self.people_now = {p["id"]: p for p in s.get("people", [])}
        self.com_now, self.vel_now = com, vel

        if math.hypot(*vel) <= REST and math.hypot(*acc) <= REST or \
                (s.get("status") is not None and s.get("next_footstep") is None):
            self.foot_rested = True
        if s.get("reply", "fresh") != "none":
            self.counts["requested"] += 1
        if s.get("reply") == "fresh":
            self.counts["fresh"] += 1
        self.prev, self.prev_lineno = s, lineno
        self.steps += 1
        self.events_at = {}

    def check_preview(self, lineno, t, s):
        if "plan_footsteps" not in s or "horizon" not in s:
            fail(lineno, t, "preview", "a version 2 step line without plan_footsteps or horizon")
        feet, horizon = s["plan_footsteps"], s["horizon"]
        if s.get("status") is None:
            if feet or horizon:
                fail(lineno, t, "preview", "a preview but no plan followed")
            return
        expected = int(s["plan_samples"]) - int(s["sample_index"])
        if len(horizon) != expected:
            fail(lineno, t, "preview", "%d horizon points, the plan has %d samples from sample_index %d" %
                 (len(horizon), s["plan_samples"], s["sample_index"]))
        for i, sample in enumerate(s.get("plan", [])):
            if i + 1 >= len(horizon) or horizon[i + 1] != sample["com"]:
                fail(lineno, t, "preview", "plan sample %d is not the horizon's point %d" % (i + 1, i + 1))
        for a, b in zip(feet, feet[1:]):
            if a["side"] == b["side"]:
                fail(lineno, t, "preview", "two %s plan footsteps in a row" % a["side"])
        nxt = s.get("next_footstep")
        here = [i for i, f in enumerate(feet) if same_foot(f, s["support"])]
        if nxt is not None and here and (here[0] + 1 >= len(feet) or not same_foot(feet[here[0] + 1], nxt)):
            fail(lineno, t, "preview", "next_footstep is not the plan footstep after the support foot")

    def check_obstacles(self, lineno, t, s, com):
        R = self.R_obstacle
        cap = R + 1.0  # m: farther distances are not recomputed exactly
        d = self.occupancy.nearest(com[0], com[1], cap)
        clearance = d - R
        self.obstacle_clearance = clearance if d < cap else None
        if self.min_obstacle_clearance is None or clearance < self.min_obstacle_clearance:
            self.min_obstacle_clearance = clearance
        if clearance < -self.tol_con:
            self.expect_event(lineno, t, "obstacle_contact",
                              "the CoM (%.6g, %.6g) is %.6g m from an occupied cell, less than obstacle_radius %.6g"
                              % (com[0], com[1], d, R))
        logged = s.get("measured_obstacle_clearance")
        if logged is not None:
            if d < cap and abs(float(logged) - clearance) > self.tol_con:
                fail(lineno, t, "obstacles", "measured_obstacle_clearance %.9g but the occupancy gives %.9g" %
                     (float(logged), clearance))
            if d >= cap and float(logged) < cap - R - self.tol_con:
                fail(lineno, t, "obstacles", "measured_obstacle_clearance %.9g but no occupied cell is within %.3g m"
                     % (float(logged), cap))

    def period_tau(self, lineno, s):
        """The length of the period that starts at step line s."""
        if self.version < 3:
            return self.tau
        tau = s.get("tau")
        if tau is None:
            fail(lineno, s["t"], "time", "a period without a tau (no plan followed) before another step")
        return float(tau)

    def check_transition(self, lineno, a, b):
        ta, tb = float(a["t"]), float(b["t"])
        if a["jerk"] is None:
            fail(lineno, tb, "ending", "a step after the last one (jerk null at t = %.9g)" % ta)
        tau = self.period_tau(self.prev_lineno, a)
        if abs(tb - ta - tau) > TIME_EPS or b["seq"] != a["seq"] + 1:
            fail(lineno, tb, "time", "step follows t = %.9g (seq %d) but is at t = %.9g (seq %d)" %
                 (ta, a["seq"], tb, b["seq"]))
        j = a["jerk"]
        # (7.4a)-(7.5), per axis: x' = A x + B j
        A = ((1.0, tau, tau * tau / 2.0), (0.0, 1.0, tau), (0.0, 0.0, 1.0))
        B = (tau ** 3 / 6.0, tau * tau / 2.0, tau)
        names = ("com", "com_vel", "com_acc")
        for i in range(2):
            x = (a["com"][i], a["com_vel"][i], a["com_acc"][i])
            for r in range(3):
                expected = sum(A[r][c] * x[c] for c in range(3)) + B[r] * j[i]
                got = b[names[r]][i]
                if abs(got - expected) > self.tol_dyn * max(1.0, abs(expected)):
                    fail(lineno, tb, "dynamics (7.4)", "%s[%d] = %.12g but A x + B jerk = %.12g" %
                         (names[r], i, got, expected))
        # support foot
        sa, sb = a["support"], b["support"]
        ea, eb = float(a["step_elapsed"]), float(b["step_elapsed"])
        if same_foot(sa, sb):
            if abs(eb - (ea + tau)) > 1e-9:
                fail(lineno, tb, "support", "step_elapsed %.9g after %.9g on the same foot" % (eb, ea))
        else:
            self.check_duration(lineno, tb, sa)
            if ea + tau < float(sa["duration"]) - 1e-6:
                fail(lineno, tb, "support", "the support foot changed %.3g s before its step ended" %
                     (float(sa["duration"]) - ea - tau))
            if eb > 1e-6 + max(0.0, ea + tau - float(sa["duration"])):
                fail(lineno, tb, "support", "step_elapsed %.9g on a new foot" % eb)
            nxt = a.get("next_footstep")
            if nxt is not None and not same_foot(nxt, sb, 1e-9):
                fail(lineno, tb, "support", "the new foot is not the plan's next footstep")
            # 7.11c and alternation
            if sb["side"] == sa["side"]:
                self.expect_event(lineno, tb, "step_placement", "two %s feet in a row" % sb["side"])
            else:
                margin = placement_margin(sa, sb, self.w + self.d0)
                if margin < -self.tol_con:
                    self.expect_event(lineno, tb, "step_placement",
                                      "the new %s foot is %.3g m too close laterally (7.11c)" %
                                      (sb["side"], -margin))
            # Never allowed (the simulator does not report it as a failure).
            depth = box_overlap(sa, sb, self.l, self.w)
            if depth > self.tol_con:
                fail(lineno, tb, "overlap", "the new %s foot overlaps the previous one by %.3g m (rotated boxes)"
                     % (sb["side"], depth))
        # crowd: constant velocity
        before = {p["id"]: p for p in a.get("people", [])} if self.inattentive else {}
        for p in b.get("people", []):
            q = before.get(p["id"])
            if q is None:
                continue
            for k, v in (("x", "vx"), ("y", "vy")):
                expected = q[k] + q[v] * tau
                if abs(p[k] - expected) > 1e-9 * max(1.0, abs(expected)) or p[v] != q[v]:
                    fail(lineno, tb, "crowd", "person %s does not move at constant velocity" % p["id"])

    def check_duration(self, lineno, t, foot):
        """The foot the robot steps off, as planned: within [N_s tau_min, N_s tau_max]."""
        rested, self.foot_rested = self.foot_rested, False
        if self.version < 3 or rested:
            return
        d = float(foot["duration"])
        lo, hi = self.samples_per_step * self.tau_min, self.samples_per_step * self.tau_max
        if d < lo - 1e-6 or d > hi + 1e-6:
            fail(lineno, t, "duration", "the %s foot stepped off lasted %.6g s, outside [N_s tau_min, N_s tau_max]"
                 " = [%.6g, %.6g] s" % (foot["side"], d, lo, hi))

    def check_plan(self, lineno, t, s):
        """The fresh plan's predictions against the constraints at its tau and yaws (reported
        after the line's own violations are settled)."""
        if self.plan_violation is not None or s.get("status") is None:
            return
        tau, feet = float(s["tau"]), s["plan_footsteps"]
        if not feet:
            return
        k0 = int(s["sample_index"])

        def violation(check, message):
            self.plan_violation = (lineno, t, check, "the plan for state %s: %s" % (s.get("plan_state_seq"), message))

        def foot_of(j):  # the footstep of sample sample_index + j (at t + j tau)
            tj = t + j * tau
            for f in feet:
                if tj < float(f["start_time"]) + float(f["duration"]) - TIME_EPS:
                    return f
            return feet[-1]

        tol = self.tol_con
        for a, b in zip(feet, feet[1:]):
            m = placement_margin(a, b, self.w + self.d0)
            if m < -tol:
                return violation("plan (7.11c)", "footstep at t = %.4g is %.3g m too close laterally" %
                                 (float(b["start_time"]), -m))
            depth = box_overlap(a, b, self.l, self.w)
            if depth > tol:
                return violation("plan (overlap)", "footstep at t = %.4g overlaps the previous one by %.3g m" %
                                 (float(b["start_time"]), depth))
        for i, sample in enumerate(s.get("plan", []), start=1):
            f = foot_of(i)
            m = box_margin(foot_frame(f, sample["cop"]), (-self.l / 2, -self.w / 2), (self.l / 2, self.w / 2))
            if m < -tol:
                return violation("plan (7.11a)", "sample %d's CoP is %.3g m outside its %s foot (theta %.4g)" %
                                 (k0 + i, -m, f["side"], f["theta"]))
        for j, com in enumerate(s["horizon"]):
            f = foot_of(j)
            lo_y, hi_y = (-self.W, 0.0) if f["side"] == "left" else (0.0, self.W)
            m = box_margin(foot_frame(f, com), (-self.L / 2, lo_y), (self.L / 2, hi_y))
            if m < -tol:
                return violation("plan (7.11b)", "sample %d's CoM is %.3g m outside its region" % (k0 + j, -m))
        return None

    # ---- events ----
    def on_event(self, lineno, e):
        t = float(e["t"])
        if self.prev is None or abs(float(self.prev["t"]) - t) > 1e-9:
            fail(lineno, t, "event", "event at t = %.9g does not follow the step of its time" % t)
        self.events_at.setdefault(round(t, 9), []).append(e)
        kind = e.get("kind")
        if kind not in ("collision", "failure", "alarm", "goal_reached", "planner_lost", "planner_back"):
            fail(lineno, t, "event", "unknown event kind %r" % kind)
        if kind == "collision":
            self.check_collision_event(lineno, t, e)
            self.collision_logged = True
        if kind == "failure":
            self.check_failure_event(lineno, t, e)
        if kind in ("collision", "failure"):
            self.outcome_events[kind] += 1
            if self.ended is None:
                self.ended = (lineno, kind)

    def check_collision_event(self, lineno, t, e):
        p = self.people_now.get(e.get("person_id"))
        if p is None:
            fail(lineno, t, "collision", "person %r of the event is not in the step" % e.get("person_id"))
        com, vel = self.com_now, self.vel_now
        dx, dy = p["x"] - com[0], p["y"] - com[1]
        d = math.hypot(dx, dy)
        radius = p.get("radius", self.D_person) if p.get("radius", 0) > 0 else self.D_person
        if d >= self.D_robot + radius + 1e-9:
            fail(lineno, t, "collision", "collision logged at distance %.6g >= %.6g" % (d, self.D_robot + radius))
        n = (dx / d, dy / d) if d > 0 else (1.0, 0.0)
        robot_v = n[0] * vel[0] + n[1] * vel[1]
        person_v = -(n[0] * p["vx"] + n[1] * p["vy"])
        if abs(robot_v - e["robot_velocity"]) > 1e-9 or abs(person_v - e["person_velocity"]) > 1e-9:
            fail(lineno, t, "collision", "velocities (%.6g, %.6g) logged, n.c_dot = %.6g, -n.m_dot = %.6g" %
                 (e["robot_velocity"], e["person_velocity"], robot_v, person_v))

    def check_failure_event(self, lineno, t, e):
        # A logged constraint failure must be a real violation of that constraint.
        kind = e.get("failure")
        pending_kinds = {k for (_, pt, k, _, _) in self.pending if abs(pt - t) <= 1e-9}
        if kind in ("cop_outside_support", "com_outside_region", "step_placement") and kind not in pending_kinds:
            fail(lineno, t, kind_check(kind), "a %s failure is logged but the state satisfies it" % kind)
        if kind == "obstacle_contact" and self.occupancy is not None:
            if kind not in pending_kinds:
                fail(lineno, t, "obstacles", "an obstacle_contact failure is logged but the CoM is clear of the map")
            logged = e.get("clearance")
            if logged is None or self.obstacle_clearance is None or \
                    abs(float(logged) - self.obstacle_clearance) > self.tol_con:
                fail(lineno, t, "obstacles", "obstacle_contact clearance %r but the occupancy gives %r" %
                     (logged, self.obstacle_clearance))

    # ---- summary ----
    def on_summary(self, lineno, s):
        self.settle_pending()
        self.raise_plan_violation()
        if s.get("states_sent") != self.counts["requested"]:
            fail(lineno, None, "summary", "states_sent %r but %d steps requested a plan" %
                 (s.get("states_sent"), self.counts["requested"]))
        if s.get("plans_received") != self.counts["fresh"]:
            fail(lineno, None, "summary", "plans_received %r but %d steps got a fresh plan" %
                 (s.get("plans_received"), self.counts["fresh"]))
        expected = "collision" if self.ended and self.ended[1] == "collision" else \
            ("failure" if self.ended else "completed")
        if s.get("outcome") != expected:
            fail(lineno, None, "summary", "outcome %r but the events say %r" % (s.get("outcome"), expected))
        self.summary = s


def kind_check(kind):
    return {"cop_outside_support": "7.11a", "com_outside_region": "7.11b",
            "step_placement": "7.11c", "collision": "collision",
            "obstacle_contact": "obstacles"}.get(kind, kind)


def occupancy_file(path, explicit):
    """--map-occupancy, else the sidecar RUN.jsonl.map.json when it exists, else None."""
    if explicit:
        return explicit
    sidecar = path + ".map.json"
    return sidecar if os.path.isfile(sidecar) else None


def check(path, tol_dyn, tol_con, occupancy_path=None):
    occupancy = None
    if occupancy_path is not None:
        try:
            occupancy = Occupancy(occupancy_path)
        except (KeyError, TypeError, IndexError, ValueError) as e:
            raise Violation("occupancy: %s: malformed: %s" % (occupancy_path, e))
    checker = Checker(tol_dyn, tol_con, occupancy)
    with open(path) as f:
        lines = f.read().splitlines()
    if not lines:
        raise Violation("line 1: header: the log is empty")
    for lineno, text in enumerate(lines, start=1):
        if not text.strip():
            continue
        try:
            obj = json.loads(text)
        except ValueError as e:
            raise Violation("line %d: json: %s" % (lineno, e))
        kind = obj.get("type")
        if lineno == 1 and kind != "header":
            fail(lineno, None, "header", "the first line is not a header")
        if checker.summary is not None:
            fail(lineno, None, "summary", "a line after the summary")
        try:
            if kind == "header":
                if lineno != 1:
                    fail(lineno, None, "header", "a second header")
                checker.on_header(lineno, obj)
            elif kind == "step":
                checker.on_step(lineno, obj)
            elif kind == "event":
                checker.on_event(lineno, obj)
            elif kind == "summary":
                checker.on_summary(lineno, obj)
            else:
                fail(lineno, None, "format", "unknown line type %r" % kind)
        except (KeyError, TypeError, IndexError) as e:
            fail(lineno, None, "format", "missing or malformed field: %r" % (e,))
    if checker.summary is None:
        raise Violation("line %d: summary: the log has no summary line" % len(lines))
    return checker


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("log")
    parser.add_argument("--tol-dynamics", type=float, default=1e-9,
                        help="relative tolerance of (7.2b) and (7.4), default 1e-9")
    parser.add_argument("--tol-constraint", type=float, default=1e-6,
                        help="slack on (7.11a-c) in m, default 1e-6 (the simulator's)")
    parser.add_argument("--map-occupancy", default=None,
                        help="2D occupancy JSON of the map (default: LOG.map.json when it exists)")
    args = parser.parse_args()
    try:
        occupancy = occupancy_file(args.log, args.map_occupancy)
        checker = check(args.log, args.tol_dynamics, args.tol_constraint, occupancy)
    except OSError as e:
        print("check_runlog: cannot read %s: %s" % (args.log, e), file=sys.stderr)
        return 2
    except Violation as v:
        print("check_runlog: FAIL %s: %s" % (args.log, v), file=sys.stderr)
        return 1
    s = checker.summary
    obstacles = ""
    if checker.occupancy is not None:
        obstacles = ", obstacles checked against %d cells (smallest clearance %.4f m)" % (
            checker.occupancy.cells, checker.min_obstacle_clearance if checker.min_obstacle_clearance is not None
            else float("nan"))
    elif checker.header is not None and checker.header.get("map"):
        obstacles = ", obstacles not checked (no occupancy file)"
    print("check_runlog: OK %s: %d steps, outcome %s, states %s, plans %s%s" %
          (args.log, checker.steps, s.get("outcome"), s.get("states_sent"), s.get("plans_received"), obstacles))
    return 0


if __name__ == "__main__":
    sys.exit(main())
