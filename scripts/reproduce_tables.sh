#!/usr/bin/env bash
# Reproduces thesis tables 8.5 and 8.6 (section 8.2, table 8.4 parameters):
# 4 strategies x 9 uncertainty settings x N crowds (default 100) of 16 people
# walking against the robot at 0.5 m/s, H = 1.8 s, D_fov = 4 m, 20 s each.
# Writes out/tables/<strategy>_dp<D_p>_dv<D_v>/ and docs/results_tables.md.
#   scripts/reproduce_tables.sh [CROWDS] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
crowds=${1:-100}
jobs=${2:-2}
eval_bin=${SAFEWALK_EVAL:-build/bin/safewalk-eval}
[ -x "$eval_bin" ] || { echo "reproduce_tables: $eval_bin not built (run scripts/bootstrap)" >&2; exit 1; }
start=$(date +%s)
for strategy in emergency_stop deferrable_stop mitigation mitigation_relaxed; do
  for dp in 0 0.15 0.30; do
    for dv in 0 0.05 0.10; do
      out=out/tables/${strategy}_dp${dp}_dv${dv}
      echo "== $strategy D_p=$dp D_v=$dv -> $out"
      "$eval_bin" --strategy "$strategy" --crowds "$crowds" --seed 1 --persons 16 --crowd-speed 0.5 \
        --horizon 1.8 --fov 4 --dp "$dp" --dv "$dv" --duration 20 --jobs "$jobs" --out "$out" 2>/dev/null | tail -3
    done
  done
done
end=$(date +%s)
echo "tables: $((end - start)) s wall clock for 4 x 9 x $crowds runs with --jobs $jobs"
echo "$((end - start))" > out/tables/wall_seconds.txt
/usr/bin/python3 scripts/results.py tables out/tables docs/results_tables.md
