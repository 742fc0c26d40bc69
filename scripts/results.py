#!/usr/bin/python3
"""Turns safewalk-eval outputs into the thesis's tables and figure.

  results.py tables DIR OUT.md [NOTE]
                                 tables 8.5 / 8.6 beside the thesis's values from
                                 scripts/reproduce_tables.sh's DIR/seed<S>/, DIR/pooled/
                                 and DIR/paired/ (NOTE: a line written above them)
  results.py fov DIR OUT.png     figure 8.1: failure rate and median
                                 anticipation time against the field of view
  results.py crowds DIR OUT.md   the evaluation beyond the thesis from
                                 scripts/reproduce_crowds.sh's DIR/pooled/ and DIR/paired/
                                 (the tables; OUT.md keeps what is written below its
                                 "<!-- tables end -->" line)
"""
import json
import os
import sys

# Thesis tables 8.5 and 8.6: (D_p, D_v) -> (robot v, person v, failure %).
THESIS = {
    "emergency_stop": {
        (0, 0): (-0.04, 0.48, 27), (0, 0.05): (0.00, 0.52, 34), (0, 0.10): (0.00, 0.41, 36),
        (0.15, 0): (-0.01, 0.44, 28), (0.15, 0.05): (0.00, 0.40, 38), (0.15, 0.10): (0.00, 0.41, 38),
        (0.30, 0): (0.00, 0.46, 34), (0.30, 0.05): (0.00, 0.50, 40), (0.30, 0.10): (0.00, 0.41, 39)},
    "deferrable_stop": {
        (0, 0): (-0.05, 0.36, 32), (0, 0.05): (0.00, 0.55, 15), (0, 0.10): (0.00, 0.55, 9),
        (0.15, 0): (-0.01, 0.42, 31), (0.15, 0.05): (0.00, 0.52, 15), (0.15, 0.10): (0.00, 0.55, 9),
        (0.30, 0): (0.00, 0.45, 35), (0.30, 0.05): (0.00, 0.55, 15), (0.30, 0.10): (0.00, 0.53, 9)},
    "mitigation": {
        (0, 0): (-0.33, 0.39, 19), (0, 0.05): (-0.71, 0.60, 4), (0, 0.10): (-0.53, 0.59, 2),
        (0.15, 0): (-0.19, 0.49, 15), (0.15, 0.05): (-0.74, 0.58, 5), (0.15, 0.10): (-0.64, 0.58, 2),
        (0.30, 0): (-0.14, 0.56, 15), (0.30, 0.05): (-0.48, 0.58, 5), (0.30, 0.10): (-0.28, 0.57, 2)},
    "mitigation_relaxed": {
        (0, 0): (-0.60, 0.39, 21), (0, 0.05): (None, None, 11), (0, 0.10): (None, None, 13),
        (0.15, 0): (None, None, 22), (0.15, 0.05): (None, None, 10), (0.15, 0.10): (None, None, 13),
        (0.30, 0): (None, None, 27), (0.30, 0.05): (None, None, 12), (0.30, 0.10): (None, None, 13)},
}
TITLES = {
    "emergency_stop": "Table 8.5 (a) — Hierarchy 1: emergency stop",
    "deferrable_stop": "Table 8.5 (b) — Hierarchy 1: deferrable emergency stop",
    "mitigation": "Table 8.6 (a) — Hierarchy 3: relaxation of collision avoidance (mitigation)",
    "mitigation_relaxed": "Table 8.6 (b) — Hierarchy 4: relaxation of collision avoidance and feasibility",
}
DP = ["0", "0.15", "0.30"]
DV = ["0", "0.05", "0.10"]


# The paired comparisons of the tables (safewalk-eval compare): (a, b, what
# the thesis reports for a and b).
PAIRS = [("mitigation", "emergency_stop"), ("deferrable_stop", "emergency_stop"),
         ("mitigation_relaxed", "mitigation")]
HEADLINE = ("0.15", "0.10")  # the setting of the headline claim (thesis: mitigation 2% vs emergency stop 38%)


def fmt(v, digits=2):
    if v is None:
        return "-"
    text = f"{v:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text  # no "-0.00" for round-off


def load(path):
    """A JSON file's content, None when it does not exist."""
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def seeds_of(root):
    """The seed folders of a reproduction (root/seed<S>/), in seed order."""
    names = [n for n in os.listdir(root) if n.startswith("seed") and n[4:].isdigit()]
    return sorted(names, key=lambda n: int(n[4:]))


def pct(s, key):
    """'rate% [low, high]' of a summary's rate and its ci95, in percent."""
    v, ci = s.get(key), s.get("ci95", {}).get(key)
    if v is None:
        return "-"
    return f"{100 * v:.0f} [{100 * ci[0]:.0f}, {100 * ci[1]:.0f}]" if ci else f"{100 * v:.0f}"


def med(s, key, digits=2):
    """'median [low, high]' of a summary's median and its ci95."""
    v, ci = s.get(key), s.get("ci95", {}).get(key)
    if v is None:
        return "-"
    return f"{fmt(v, digits)} [{fmt(ci[0], digits)}, {fmt(ci[1], digits)}]" if ci else fmt(v, digits)


def against(thesis, s, key, scale=1.0, digits=2):
    """The thesis's value, marked '†' when outside our pooled 95% interval of key."""
    if thesis is None:
        return "-"
    text = f"{thesis:.0f}" if scale == 100 else fmt(thesis, digits)
    ci = s.get("ci95", {}).get(key)
    outside = ci is not None and not (scale * ci[0] - 1e-9 <= thesis <= scale * ci[1] + 1e-9)
    return text + " †" if outside else text


def p_text(p):
    return f"{p:.2g}" if p >= 1e-4 else "<1e-4"


def paired_row(label, c):
    lo, hi = c["rate_difference_ci95"] or (None, None)
    return (f"| {label} | {c['pairs']} | {100 * c['a_failure_rate']:.0f} | {100 * c['b_failure_rate']:.0f} "
            f"| {c['a_only']} | {c['b_only']} | {100 * c['rate_difference']:+.0f} [{100 * lo:+.0f}, {100 * hi:+.0f}] "
            f"| {p_text(c['mcnemar_p'])} |")


def tables(root, out_md, note=""):
    seeds = seeds_of(root)
    if not seeds:
        sys.exit(f"results.py: {root} has no seed<S>/ folder (scripts/reproduce_tables.sh writes them)")
    pooled_root = os.path.join(root, "pooled")
    wall = load(os.path.join(root, "wall_seconds.json"))
    lines = [note, ""] if note else []
    runs = [load(os.path.join(pooled_root, f"{st}_dp{dp}_dv{dv}", "summary.json"))
            for st in TITLES for dp in DP for dv in DV]
    crowds = {s["params"]["crowds"] for s in runs if s}
    lines += [f"Seeds {', '.join(n[4:] for n in seeds)} x {', '.join(str(c) for c in sorted(crowds))} crowds per "
              "setting. Failure %: pooled over the seeds with its 95% Wilson interval, then each seed's rate; "
              "velocities, progress: pooled medians with 95% percentile-bootstrap intervals. "
              "† marks a thesis value outside our pooled 95% interval (the thesis's value taken as exact: "
              "its own 100 runs add up to about ±10 points of noise to a rate, and a value just outside can still be noise). Progress: signed distance covered "
              "along the reference (m, median); backwards: runs whose progress is negative (%). "
              "Metrics: docs/results.md.", ""]
    for strategy, title in TITLES.items():
        cells = [(dp, dv) for dp in DP for dv in DV
                 if os.path.exists(os.path.join(pooled_root, f"{strategy}_dp{dp}_dv{dv}", "summary.json"))]
        if not cells:
            continue  # a strategy this run did not include
        lines += [f"### {title}", "",
                  "| D_p [m] | D_v [m/s] | failure %, ours [95%] | per seed | failure %, thesis "
                  "| collisions % | other failures [runs] | robot v, ours | robot v, thesis | person v, ours "
                  "| person v, thesis | progress [m] | backwards % | solve p50 / p99 [ms] |",
                  "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
        for dp, dv in cells:
            cell = f"{strategy}_dp{dp}_dv{dv}"
            s = load(os.path.join(pooled_root, cell, "summary.json"))
            per_seed = [load(os.path.join(root, n, cell, "summary.json")) for n in seeds]
            per_seed_text = " / ".join(f"{100 * p['failure_rate']:.0f}" if p else "-" for p in per_seed)
            t = THESIS[strategy][(float(dp), float(dv))]
            kinds = {k: v for k, v in s.get("failure_kinds", {}).items() if k != "collision"}
            other = ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())) or "0"
            lines.append(
                f"| {dp} | {dv} | {pct(s, 'failure_rate')} | {per_seed_text} | {against(t[2], s, 'failure_rate', 100)} "
                f"| {100 * s['collision_rate']:.0f} | {other} "
                f"| {med(s, 'median_robot_collision_velocity')} | {against(t[0], s, 'median_robot_collision_velocity')} "
                f"| {med(s, 'median_person_collision_velocity')} | {against(t[1], s, 'median_person_collision_velocity')} "
                f"| {med(s, 'median_progress')} | {pct(s, 'backward_rate')} "
                f"| {s['solve_ms']['p50']:.2f} / {s['solve_ms']['p99']:.2f} |")
        lines.append("")
    paired = paired_section(root, seeds)
    if paired:
        lines += paired
    if wall:
        lines += [f"Wall clock: {wall['seconds']} s for {wall['evaluations']} evaluations of {wall['crowds']} crowds "
                  f"with --jobs {wall['jobs']} (a shared machine: an indication only).", ""]
    open(out_md, "w").write("\n".join(lines))
    print(f"wrote {out_md}")


def paired_section(root, seeds):
    """Paired comparisons (same crowds, crowd by crowd): the headline setting per
    seed and pooled, then every setting pooled."""
    paired_root = os.path.join(root, "paired")
    if not os.path.isdir(paired_root):
        return []
    header = ["| comparison | pairs | a failure % | b failure % | a only | b only | a - b, points [95%] "
              "| McNemar p |", "|---|---|---|---|---|---|---|---|"]
    lines = ["### Paired comparisons on the same crowds", "",
             "Strategy a against strategy b on the same crowds: crowds where only a failed, only b failed, "
             "the difference of the failure rates with its 95% paired-bootstrap interval, McNemar's exact "
             "test (two-sided) on the discordant crowds.", ""]
    dp, dv = HEADLINE
    for a, b in PAIRS:
        rows = []
        for n in seeds + ["pooled"]:
            c = load(os.path.join(paired_root, f"{a}_vs_{b}_dp{dp}_dv{dv}_{n}.json"))
            if c:
                rows.append(paired_row(f"{a} vs {b}, D_p {dp}, D_v {dv}, {'seeds pooled' if n == 'pooled' else n}", c))
        for pdp in DP:
            for pdv in DV:
                if (pdp, pdv) == HEADLINE:
                    continue
                c = load(os.path.join(paired_root, f"{a}_vs_{b}_dp{pdp}_dv{pdv}_pooled.json"))
                if c:
                    rows.append(paired_row(f"{a} vs {b}, D_p {pdp}, D_v {pdv}, seeds pooled", c))
        if rows:
            lines += header + rows + [""]
    return lines if len(lines) > 4 else []


def fov(root, out_png):
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("results.py: matplotlib missing: apt-get install python3-matplotlib")
    hs, speeds, fovs = ["1.0", "1.8", "2.6"], ["0.25", "0.5", "1", "1.5", "2"], ["0.5", "1", "2", "3", "4"]
    fig, axes = plt.subplots(len(hs), 2, figsize=(11, 10), sharex=True)
    rows = []
    for r, h in enumerate(hs):
        for v in speeds:
            rates, antic, xs = [], [], []
            for f in fovs:
                path = os.path.join(root, f"H{h}_v{v}_fov{f}", "summary.json")
                if not os.path.exists(path):
                    continue
                s = json.load(open(path))
                xs.append(float(f))
                rates.append(100 * s["failure_rate"])
                antic.append(s["median_anticipation_time"] if s["median_anticipation_time"] is not None else float("nan"))
                rows.append((h, v, f, 100 * s["failure_rate"], s["median_anticipation_time"], s["runs"]))
            if not xs:
                continue
            # threshold (8.1): D_fov >= H (m_x + c_ref)
            thr = float(h) * (float(v) + 0.5)
            axes[r, 0].plot(xs, rates, marker="o", label=f"crowd {v} m/s (8.1: {thr:.1f} m)")
            axes[r, 1].plot(xs, antic, marker="o", label=f"crowd {v} m/s")
        axes[r, 0].set_ylabel(f"H = {h} s\nfailure rate [%]")
        axes[r, 1].set_ylabel("median anticipation [s]")
        axes[r, 1].axhline(float(h), color="grey", ls=":", lw=1)
        axes[r, 0].legend(fontsize=7)
        axes[r, 0].grid(alpha=0.3)
        axes[r, 1].grid(alpha=0.3)
    axes[-1, 0].set_xlabel("field of view D_fov [m]")
    axes[-1, 1].set_xlabel("field of view D_fov [m]")
    fig.suptitle("Figure 8.1 reproduced: emergency stop, 16 people, no uncertainty")
    fig.tight_layout()
    fig.savefig(out_png, dpi=110)
    md = os.path.splitext(out_png)[0] + ".md"
    with open(md, "w") as f:
        f.write("| H [s] | crowd v [m/s] | D_fov [m] | failure % | median anticipation [s] | runs |\n|---|---|---|---|---|---|\n")
        for h, v, fv, rate, a, n in rows:
            f.write(f"| {h} | {v} | {fv} | {rate:.0f} | {fmt(a)} | {n} |\n")
    print(f"wrote {out_png} and {md}")


# The crowds and sensors of scripts/reproduce_crowds.sh, in table order.
CROWDS = {"inattentive": "inattentive (constant velocity, the thesis's)",
          "social_force": "social force (Helbing-Molnar)",
          "orca": "ORCA (reciprocal velocity obstacles)",
          "social_groups": "social force, groups and standing people"}
SENSORS = {"perfect": "perfect", "realistic": "noise, occlusion, latency"}
TABLES_END = "<!-- tables end -->"


def crowds(root, out_md):
    pooled, paired = os.path.join(root, "pooled"), os.path.join(root, "paired")
    if not os.path.isdir(pooled):
        sys.exit(f"results.py: {root} has no pooled/ folder (scripts/reproduce_crowds.sh writes it)")
    seeds = seeds_of(root)
    wall = load(os.path.join(root, "wall_seconds.json"))
    lines = ["# Beyond the thesis: crowds that steer, a sensor that errs", "",
             "<!-- written by scripts/results.py crowds; edit below the tables-end line -->", "",
             f"Seeds {', '.join(n[4:] for n in seeds)}; each cell pools them "
             "(rates with their 95% Wilson interval, medians with 95% percentile-bootstrap intervals). "
             "D_p = 0.15 m, D_v = 0.10 m/s, 16 people walking against the robot at 0.5 m/s, H = 1.8 s, "
             "D_fov = 4 m, 20 s runs. Progress: signed distance covered along the reference (m); "
             "backwards: runs ending behind their start; clearance: smallest distance between the bodies "
             "of the robot and any person (m); comfort: time within d_ref of a person (s).", ""]
    for sensor, sensor_title in SENSORS.items():
        lines += [f"### Sensor: {sensor_title}", "",
                  "| crowd | strategy | failure % [95%] | collisions % | progress [m] | backwards % "
                  "| min clearance [m] | comfort time [s] | runs |",
                  "|---|---|---|---|---|---|---|---|---|"]
        for crowd, crowd_title in CROWDS.items():
            for strategy in TITLES:
                s = load(os.path.join(pooled, f"{strategy}_{crowd}_{sensor}", "summary.json"))
                if not s:
                    continue
                lines.append(f"| {crowd_title} | {strategy} | {pct(s, 'failure_rate')} | "
                             f"{100 * s['collision_rate']:.0f} | {med(s, 'median_progress')} | "
                             f"{pct(s, 'backward_rate')} | {med(s, 'median_min_person_clearance')} | "
                             f"{med(s, 'median_comfort_time', 1)} | {s['runs']} |")
        lines.append("")
    header = ["| comparison | pairs | a failure % | b failure % | a only | b only | a - b, points [95%] "
              "| McNemar p |", "|---|---|---|---|---|---|---|---|"]
    rows = []
    for crowd in CROWDS:
        for sensor in SENSORS:
            for a in ("mitigation", "deferrable_stop"):
                c = load(os.path.join(paired, f"{a}_vs_emergency_stop_{crowd}_{sensor}.json"))
                if c:
                    rows.append(paired_row(f"{a} vs emergency_stop, {crowd}, {sensor}", c))
    if rows:
        lines += ["### Paired: the strategies against the emergency stop, on the same crowds", ""] + header + rows + [""]
    rows = []
    for crowd in CROWDS:
        for strategy in TITLES:
            c = load(os.path.join(paired, f"{strategy}_realistic_vs_perfect_{crowd}.json"))
            if c:
                rows.append(paired_row(f"{strategy}, {crowd}: realistic vs perfect sensor", c))
    for crowd in ("social_force", "orca"):
        for strategy in TITLES:
            c = load(os.path.join(paired, f"{strategy}_{crowd}_vs_inattentive_perfect.json"))
            if c:
                rows.append(paired_row(f"{strategy}, perfect sensor: {crowd} vs inattentive", c))
    if rows:
        lines += ["### Paired: what the sensor and the crowd model change, strategy by strategy", ""] + header + rows + [""]
    if wall:
        lines += [f"Wall clock: {wall['seconds']} s for {wall['evaluations']} evaluations of {wall['crowds']} crowds "
                  f"with --jobs {wall['jobs']} (a shared machine: an indication only).", ""]
    kept = ""
    if os.path.exists(out_md):
        text = open(out_md).read()
        if TABLES_END in text:
            kept = text.split(TABLES_END, 1)[1]
    open(out_md, "w").write("\n".join(lines) + "\n" + TABLES_END + kept)
    print(f"wrote {out_md}")


if __name__ == "__main__":
    if sys.argv[1:2] == ["tables"] and len(sys.argv) in (4, 5):
        tables(*sys.argv[2:])
    elif sys.argv[1:2] == ["crowds"] and len(sys.argv) == 4:
        crowds(sys.argv[2], sys.argv[3])
    elif sys.argv[1:2] == ["fov"] and len(sys.argv) == 4:
        fov(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
