#!/usr/bin/env bash
# Reproduces thesis tables 8.5 and 8.6 (section 8.2, table 8.4 parameters):
# 4 strategies x 9 uncertainty settings x N crowds (default 100) of 16 people
# walking against the robot at 0.5 m/s, H = 1.8 s, D_fov = 4 m, 20 s each.
# Writes out/tables/<strategy>_dp<D_p>_dv<D_v>/ and docs/results_tables.md.
#   scripts/reproduce_tables.sh [CROWDS] [JOBS]
# Variants (scripts/reproduce_split_uncertainty.sh uses them):
#   SAFEWALK_TABLE_CONFIG=FILE      planner configuration (default config/server.yaml)
#   SAFEWALK_TABLE_STRATEGIES="..." the strategies to run (default: the four of the tables)
#   SAFEWALK_TABLE_OUT=DIR          output folder (default out/tables)
#   SAFEWALK_TABLE_MD=FILE          the markdown written (default docs/results_tables.md)
#   SAFEWALK_TABLE_DV_SCALE=K       run D_v = K x the table's value (default 1); folders and
#                                   the markdown keep the table's labels, compared with the
#                                   thesis's cell of that label (scripts/reproduce_dv_per_sample.sh)
#   SAFEWALK_TABLE_NOTE="..."       a line written above the markdown's tables
set -euo pipefail
cd "$(dirname "$0")/.."
crowds=${1:-100}
jobs=${2:-2}
eval_bin=${SAFEWALK_EVAL:-build/bin/safewalk-eval}
config=${SAFEWALK_TABLE_CONFIG:-config/server.yaml}
strategies=${SAFEWALK_TABLE_STRATEGIES:-emergency_stop deferrable_stop mitigation mitigation_relaxed}
out_root=${SAFEWALK_TABLE_OUT:-out/tables}
md=${SAFEWALK_TABLE_MD:-docs/results_tables.md}
dv_scale=${SAFEWALK_TABLE_DV_SCALE:-1}
note=${SAFEWALK_TABLE_NOTE:-}
[ -x "$eval_bin" ] || { echo "reproduce_tables: $eval_bin not built (run scripts/bootstrap)" >&2; exit 1; }
[ -f "$config" ] || { echo "reproduce_tables: no configuration $config" >&2; exit 1; }
mkdir -p "$out_root"
start=$(date +%s)
n=0
for strategy in $strategies; do
  for dp in 0 0.15 0.30; do
    for dv in 0 0.05 0.10; do
      out=$out_root/${strategy}_dp${dp}_dv${dv}
      run_dv=$(awk -v a="$dv" -v k="$dv_scale" 'BEGIN { printf "%.6g", a * k }')
      echo "== $strategy D_p=$dp D_v=$dv (run with $run_dv) -> $out"
      "$eval_bin" --strategy "$strategy" --crowds "$crowds" --seed 1 --persons 16 --crowd-speed 0.5 \
        --horizon 1.8 --fov 4 --dp "$dp" --dv "$run_dv" --duration 20 --jobs "$jobs" --config "$config" \
        --out "$out" 2>/dev/null | tail -3
      n=$((n + 1))
    done
  done
done
end=$(date +%s)
echo "tables: $((end - start)) s wall clock for $n x $crowds runs with --jobs $jobs ($config)"
echo "$((end - start))" > "$out_root/wall_seconds.txt"
/usr/bin/python3 scripts/results.py tables "$out_root" "$md" "$note"
