#!/usr/bin/python3
"""Turns safewalk-eval outputs into the thesis's tables and figure.

  results.py tables DIR OUT.md [NOTE]
                                 tables 8.5 / 8.6 beside the thesis's values
                                 (NOTE: a line written above them)
  results.py fov DIR OUT.png     figure 8.1: failure rate and median
                                 anticipation time against the field of view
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


def fmt(v, digits=2):
    if v is None:
        return "-"
    text = f"{v:.{digits}f}"
    return text[1:] if text.startswith("-") and float(text) == 0.0 else text  # no "-0.00" for round-off


def tables(root, out_md, note=""):
    lines = [note, ""] if note else []
    for strategy, title in TITLES.items():
        if not any(os.path.exists(os.path.join(root, f"{strategy}_dp{dp}_dv{dv}", "summary.json"))
                   for dp in DP for dv in DV):
            continue  # a strategy this run did not include
        lines += [f"### {title}", "",
                  "| D_p [m] | D_v [m/s] | robot v, ours | robot v, thesis | person v, ours | person v, thesis "
                  "| failure %, ours | failure %, thesis | collisions %, ours | other failures | solve p50 / p99 [ms] |",
                  "|---|---|---|---|---|---|---|---|---|---|---|"]
        for dp in DP:
            for dv in DV:
                path = os.path.join(root, f"{strategy}_dp{dp}_dv{dv}", "summary.json")
                if not os.path.exists(path):
                    continue
                s = json.load(open(path))
                t = THESIS[strategy][(float(dp), float(dv))]
                kinds = {k: v for k, v in s.get("failure_kinds", {}).items() if k != "collision"}
                other = ", ".join(f"{k} {v}" for k, v in sorted(kinds.items())) or "0"
                lines.append(
                    f"| {dp} | {dv} | {fmt(s['median_robot_collision_velocity'])} | {fmt(t[0])} "
                    f"| {fmt(s['median_person_collision_velocity'])} | {fmt(t[1])} "
                    f"| {100 * s['failure_rate']:.0f} | {t[2]} | {100 * s['collision_rate']:.0f} | {other} "
                    f"| {s['solve_ms']['p50']:.2f} / {s['solve_ms']['p99']:.2f} |")
        lines.append("")
    open(out_md, "w").write("\n".join(lines))
    print(f"wrote {out_md}")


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


if __name__ == "__main__":
    if sys.argv[1:2] == ["tables"] and len(sys.argv) in (4, 5):
        tables(*sys.argv[2:])
    elif sys.argv[1:2] == ["fov"] and len(sys.argv) == 4:
        fov(sys.argv[2], sys.argv[3])
    else:
        sys.exit(__doc__)
