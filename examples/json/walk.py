#!/usr/bin/env python3
"""A simulated robot in Python (standard library only), planned by safewalk-server.

Talks to the server through `safewalk-bridge` (JSON lines on a pipe; the
bridge writes them on DDS and answers each state with its plan) and walks
the robot of a scenario the way safewalk-sim does:

  * every period k (t = k tau): the goals due, the crowd observation (the
    people whose body meets the perception circle), the state;
  * the plan answering the state: its first jerk applied for tau (the exact
    triple integrator per axis, as sim/src/plant.cpp), the support foot's
    step duration taken from the plan's footstep of that foot, and the
    support switched to the plan's next footstep when the step ends;
  * people walk on at constant velocity.

It checks nothing (no failure detection: safewalk-sim does that) and prints
a summary: distance walked, mean speed after 3 s, states sent, plans
received, the final CoM.

The scenario is read with `safewalk-sim --scenario FILE --print-scenario`
(the resolved scenario as JSON: start state, goals, duration, tau, people),
so that its YAML, defaults and the robot configuration's tau have one
reader, the C++ one. Maps are not walked around here: a scenario with a map
needs `safewalk-server --map`.

    safewalk-server --domain 42 &
    examples/json/walk.py --scenario config/scenarios/demo.yaml --domain 42

Exit status: 0 when the run completes, 1 on an error (one line on stderr:
no bridge, a refused line, a missing plan, a plan refusing the input),
2 for a bad command line.
"""

import argparse
import json
import math
import os
import subprocess
import sys

TIME_EPSILON = 1e-9       # s: comparisons of times built from k * tau (as the sim)
STEP_END_TOLERANCE = 1e-6 # s: "step_elapsed reached the step duration" (sim::RobotPlant)
FOOT_MATCH = 1e-6         # m, rad: "this footstep is the support foot" (the sim's same_foot)
MEAN_SPEED_FROM = 3.0     # s: the mean speed is measured after the start-up

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_BIN = os.environ.get("SAFEWALK_BIN", os.path.join(HERE, "..", "..", "build", "bin"))
DEFAULT_SCENARIO = os.path.join(HERE, "..", "..", "config", "scenarios", "demo.yaml")


class WalkError(Exception):
    """The run cannot go on (its message is the error line)."""


def vec(x, y):
    return {"x": x, "y": y}


class Plant:
    """The robot: CoM state per axis, clock, support foot and since when (sim/src/plant.cpp)."""

    def __init__(self, start):
        self.position = [start["com"]["x"], start["com"]["y"]]
        self.velocity = [start["com_velocity"]["x"], start["com_velocity"]["y"]]
        self.acceleration = [start["com_acceleration"]["x"], start["com_acceleration"]["y"]]
        self.support = dict(start["support"])
        self.step_elapsed = start["step_elapsed"]
        self.time = 0.0
        self.support["start_time"] = self.time - self.step_elapsed

    def advance(self, jerk, dt, next_foot):
        """Constant jerk for dt (7.2a in closed form); switches feet when the step ends."""
        dt2 = dt * dt
        dt3 = dt2 * dt
        for a, j in enumerate((jerk["x"], jerk["y"])):
            p, v, acc = self.position[a], self.velocity[a], self.acceleration[a]
            self.position[a] = p + v * dt + acc * (dt2 / 2.0) + j * (dt3 / 6.0)
            self.velocity[a] = v + acc * dt + j * (dt2 / 2.0)
            self.acceleration[a] = acc + j * dt
        self.time += dt
        self.step_elapsed += dt
        if self.step_elapsed + STEP_END_TOLERANCE < self.support["duration"] or next_foot is None:
            return
        overshoot = self.step_elapsed - self.support["duration"]
        if overshoot < STEP_END_TOLERANCE:
            overshoot = 0.0
        self.support = dict(next_foot)
        self.step_elapsed = overshoot
        self.support["start_time"] = self.time - overshoot

    def state(self, seq, stamp):
        """The RobotState object of safewalk-listen's schema (robot_id: the bridge's)."""
        return {
            "seq": seq,
            "stamp": stamp,
            "com": vec(*self.position),
            "com_velocity": vec(*self.velocity),
            "com_acceleration": vec(*self.acceleration),
            "support": self.support,
            "step_elapsed": self.step_elapsed,
        }


def same_foot(a, b):
    return (a["side"] == b["side"]
            and math.hypot(a["position"]["x"] - b["position"]["x"],
                           a["position"]["y"] - b["position"]["y"]) <= FOOT_MATCH
            and abs(a["theta"] - b["theta"]) <= FOOT_MATCH)


def perceive(people, com, perception_range):
    """The people whose body meets the perception circle around the CoM (4.3)."""
    return [p for p in people
            if math.hypot(p["position"]["x"] - com[0], p["position"]["y"] - com[1])
            <= perception_range + p["radius"]]


class Bridge:
    """safewalk-bridge as a child process: one JSON object a line each way."""

    def __init__(self, command):
        try:
            self.process = subprocess.Popen(command, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                            text=True, bufsize=1)
        except OSError as e:
            raise WalkError(f"cannot start {command[0]}: {e.strerror}") from e

    def send(self, kind, body):
        """Writes one input line."""
        self.process.stdin.write(json.dumps({kind: body}) + "\n")
        self.process.stdin.flush()

    def plan_for(self, seq):
        """The plan answering state `seq`; an error line (of any input line so far) ends the run."""
        while True:
            text = self.process.stdout.readline()
            if not text:
                raise WalkError(f"safewalk-bridge ended (exit status {self.process.wait()}) "
                                f"before the plan of state {seq}")
            reply = json.loads(text)
            if "error" in reply:
                raise WalkError(f"input line {reply['line']} refused: {reply['error']}")
            if reply["state_seq"] == seq:
                return reply
            # A late plan of an earlier state: not this state's answer.

    def close(self):
        self.process.stdin.close()
        return self.process.wait()


def load_scenario(args):
    command = [os.path.join(args.bin, "safewalk-sim"), "--scenario", args.scenario, "--print-scenario"]
    if args.duration is not None:
        command += ["--duration", str(args.duration)]
    try:
        done = subprocess.run(command, capture_output=True, text=True, check=False)
    except OSError as e:
        raise WalkError(f"cannot start {command[0]}: {e.strerror}") from e
    if done.returncode != 0:
        raise WalkError(done.stderr.strip() or f"{command[0]} exited with status {done.returncode}")
    return json.loads(done.stdout)


def walk(args):
    scenario = load_scenario(args)
    tau = scenario["tau"]
    periods = math.floor(scenario["duration"] / tau + TIME_EPSILON)
    plant = Plant(scenario["start"])
    people = [dict(p, position=dict(p["position"])) for p in scenario["people"]]
    perception = scenario["perception"]
    goals = list(scenario["goals"])

    command = [os.path.join(args.bin, "safewalk-bridge"), "--domain", str(args.domain),
               "--robot-id", args.robot_id, "--timeout", str(args.timeout)]
    if args.qos:
        command += ["--qos", args.qos]
    bridge = Bridge(command)
    states = plans = 0
    distance = 0.0
    com_at_3s = None
    try:
        for k in range(periods + 1):
            t = k * tau
            while goals and goals[0]["t"] <= t + TIME_EPSILON:
                goal = goals.pop(0)["goal"]
                goal.pop("robot_id", None)  # the bridge's --robot-id
                bridge.send("goal", goal)
            if com_at_3s is None and t >= MEAN_SPEED_FROM - TIME_EPSILON:
                com_at_3s = list(plant.position)
            if k == periods:
                break
            bridge.send("crowd", {
                "seq": k + 1, "stamp": t,
                "position_uncertainty": perception["position_uncertainty"],
                "velocity_uncertainty": perception["velocity_uncertainty"],
                "people": perceive(people, plant.position, perception["range"]),
            })
            bridge.send("state", plant.state(k, t))
            states += 1
            plan = bridge.plan_for(k)
            plans += 1
            if plan["status"] == "PLAN_INVALID_INPUT":
                raise WalkError(f"the planner refused the input of state {k}: {plan['message']}")
            next_foot = None
            for f, foot in enumerate(plan["footsteps"]):
                if same_foot(foot, plant.support):
                    plant.support["duration"] = foot["duration"]  # the step's duration as the plan sees it
                    if f + 1 < len(plan["footsteps"]):
                        next_foot = plan["footsteps"][f + 1]
                    break
            before = list(plant.position)
            plant.advance(plan["samples"][0]["jerk"], tau, next_foot)
            dx, dy = plant.position[0] - before[0], plant.position[1] - before[1]
            distance += math.sqrt(dx * dx + dy * dy)  # as Eigen's norm()
            for p in people:
                p["position"]["x"] += p["velocity"]["x"] * tau
                p["position"]["y"] += p["velocity"]["y"] * tau
    finally:
        status = bridge.close()
    if status != 0:
        raise WalkError(f"safewalk-bridge exited with status {status}")

    end_time = periods * tau
    mean_speed = None
    if com_at_3s is not None and end_time > MEAN_SPEED_FROM + TIME_EPSILON:
        mean_speed = math.hypot(plant.position[0] - com_at_3s[0],
                                plant.position[1] - com_at_3s[1]) / (end_time - MEAN_SPEED_FROM)
    return {
        "scenario": scenario["name"],
        "end_time": end_time,
        "distance": distance,
        "mean_speed_after_3s": mean_speed,
        "states_sent": states,
        "plans_received": plans,
        "final_com": list(plant.position),
        "final_com_vel": list(plant.velocity),
    }


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", default=DEFAULT_SCENARIO, help="scenario YAML (default: demo.yaml)")
    parser.add_argument("--bin", default=DEFAULT_BIN,
                        help="folder of safewalk-bridge and safewalk-sim (default: $SAFEWALK_BIN, else build/bin)")
    parser.add_argument("--domain", type=int, default=0, help="DDS domain id of the server (default 0)")
    parser.add_argument("--robot-id", default="robot", help="robot id (default robot)")
    parser.add_argument("--qos", help="QoS profile XML passed to the bridge")
    parser.add_argument("--timeout", type=float, default=5.0, help="s to wait for each plan (default 5)")
    parser.add_argument("--duration", type=float, help="override the scenario's duration, s")
    parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    args = parser.parse_args()
    try:
        summary = walk(args)
    except WalkError as e:
        print(f"walk.py: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps(summary))
        return 0
    print(f"scenario {summary['scenario']}: {summary['end_time']:.1f} s walked, "
          f"distance {summary['distance']:.2f} m", end="")
    if summary["mean_speed_after_3s"] is not None:
        print(f", mean speed after 3 s {summary['mean_speed_after_3s']:.3f} m/s", end="")
    print(f"\n  states sent {summary['states_sent']}, plans received {summary['plans_received']}, "
          f"final CoM ({summary['final_com'][0]:.4f}, {summary['final_com'][1]:.4f}) m")
    return 0


if __name__ == "__main__":
    sys.exit(main())
