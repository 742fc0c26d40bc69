#!/usr/bin/env bash
# Reproduces thesis tables 8.5 and 8.6 (section 8.2, table 8.4 parameters):
# 4 strategies x 9 uncertainty settings x N crowds (default 100) of 16 people
# walking against the robot at 0.5 m/s, H = 1.8 s, D_fov = 4 m, 20 s each,
# for each of several independent seeds (default 1 2 3). Writes
#   out/tables/seed<S>/<strategy>_dp<D_p>_dv<D_v>/   one evaluation per seed
#   out/tables/pooled/<strategy>_dp<D_p>_dv<D_v>/    summary.json of the seeds together
#   out/tables/paired/<a>_vs_<b>_dp<D_p>_dv<D_v>_<seed<S>|pooled>.json
#                                                    paired comparisons on the same crowds
# and docs/results_tables.md.
#   scripts/reproduce_tables.sh [CROWDS] [JOBS]
#   SAFEWALK_TABLE_SEEDS="1" scripts/reproduce_tables.sh 300 2   one seed x 300 crowds
# Variants (scripts/reproduce_split_uncertainty.sh uses them):
#   SAFEWALK_TABLE_SEEDS="S ..."    the seeds (default "1 2 3")
#   SAFEWALK_TABLE_CONFIG=FILE      planner configuration (default config/server.yaml)
#   SAFEWALK_TABLE_STRATEGIES="..." the strategies to run (default: the four of the tables)
#   SAFEWALK_TABLE_OUT=DIR          output folder (default out/tables)
#   SAFEWALK_TABLE_MD=FILE          the markdown written (default docs/results_tables.md)
#   SAFEWALK_TABLE_DV_SCALE=K       run D_v = K x the table's value (default 1); folders and
#                                   the markdown keep the table's labels, compared with the
#                                   thesis's cell of that label (scripts/reproduce_dv_per_sample.sh)
#   SAFEWALK_TABLE_NOTE="..."       a line written above the markdown's tables
#   SAFEWALK_TABLE_CELLS="DP:DV ..." the uncertainty settings to run (default: the nine, e.g.
#                                   "0.15:0.10 0:0" for the headline's and the no-uncertainty one)
#   SAFEWALK_TABLE_RUN=0            run nothing: pool, compare and write the markdown from the
#                                   evaluations present (cells missing a seed are left out)
#   SAFEWALK_TABLE_RESUME=1         keep the evaluations whose summary.json exists (an
#                                   interrupted reproduction goes on where it stopped)
#   SAFEWALK_TABLE_DURATION=SEC     every run's duration (default 20 s, the thesis's)
#   SAFEWALK_TABLE_CONTINUATION=1   the planner computes its stopping continuations (default 0:
#                                   safewalk-eval --no-continuation; a run follows one only after a
#                                   PLAN_SOLVER_FAILURE without samples, which the tables' runs never
#                                   get, and they are a fifth of the tables' CPU: docs/performance.md)
set -euo pipefail
cd "$(dirname "$0")/.."
crowds=${1:-100}
jobs=${2:-2}
eval_bin=${SAFEWALK_EVAL:-build/bin/safewalk-eval}
config=${SAFEWALK_TABLE_CONFIG:-config/server.yaml}
seeds=${SAFEWALK_TABLE_SEEDS:-1 2 3}
strategies=${SAFEWALK_TABLE_STRATEGIES:-emergency_stop deferrable_stop mitigation mitigation_relaxed}
out_root=${SAFEWALK_TABLE_OUT:-out/tables}
md=${SAFEWALK_TABLE_MD:-docs/results_tables.md}
dv_scale=${SAFEWALK_TABLE_DV_SCALE:-1}
note=${SAFEWALK_TABLE_NOTE:-}
resume=${SAFEWALK_TABLE_RESUME:-0}
run=${SAFEWALK_TABLE_RUN:-1}
duration=${SAFEWALK_TABLE_DURATION:-20}
continuation=${SAFEWALK_TABLE_CONTINUATION:-0}
case "$continuation" in 0) continuation_flag=(--no-continuation);; 1) continuation_flag=();;
  *) echo "reproduce_tables: SAFEWALK_TABLE_CONTINUATION: '$continuation' is not 0 or 1" >&2; exit 2;; esac
cells=${SAFEWALK_TABLE_CELLS:-0:0 0:0.05 0:0.10 0.15:0 0.15:0.05 0.15:0.10 0.30:0 0.30:0.05 0.30:0.10}
[ -x "$eval_bin" ] || { echo "reproduce_tables: $eval_bin not built (run scripts/bootstrap)" >&2; exit 1; }
[ -f "$config" ] || { echo "reproduce_tables: no configuration $config" >&2; exit 1; }
for seed in $seeds; do
  case "$seed" in ''|*[!0-9]*) echo "reproduce_tables: SAFEWALK_TABLE_SEEDS: '$seed' is not a seed" >&2; exit 2;; esac
done
mkdir -p "$out_root"
start=$(date +%s)
n=0
for cell in $cells; do
  dp=${cell%%:*}
  dv=${cell##*:}
  case " 0 0.15 0.30 " in *" $dp "*) ;; *) echo "reproduce_tables: SAFEWALK_TABLE_CELLS: D_p '$dp' is not a table row" >&2; exit 2;; esac
  case " 0 0.05 0.10 " in *" $dv "*) ;; *) echo "reproduce_tables: SAFEWALK_TABLE_CELLS: D_v '$dv' is not a table column" >&2; exit 2;; esac
done
for cell in $cells; do
  dp=${cell%%:*}
  dv=${cell##*:}
  for seed in $seeds; do
    for strategy in $strategies; do
      [ "$run" = 1 ] || continue
      out=$out_root/seed$seed/${strategy}_dp${dp}_dv${dv}
      run_dv=$(awk -v a="$dv" -v k="$dv_scale" 'BEGIN { printf "%.6g", a * k }')
      if [ "$resume" = 1 ] && [ -f "$out/summary.json" ]; then echo "== $out: kept"; continue; fi
      n=$((n + 1))
      echo "== seed $seed $strategy D_p=$dp D_v=$dv (run with $run_dv) -> $out"
      "$eval_bin" --strategy "$strategy" --crowds "$crowds" --seed "$seed" --persons 16 --crowd-speed 0.5 \
        --horizon 1.8 --fov 4 --dp "$dp" --dv "$run_dv" --duration "$duration" --jobs "$jobs" --config "$config" \
        "${continuation_flag[@]}" --out "$out" 2>/dev/null | head -1
    done
  done
done
end=$(date +%s)
[ "$n" -gt 0 ] || { echo "tables: no evaluation run"; start=$end; }
echo "tables: $((end - start)) s wall clock for $n x $crowds runs with --jobs $jobs ($config)"
[ "$n" -eq 0 ] || printf '{"seconds": %d, "evaluations": %d, "crowds": %d, "jobs": %d}\n' \
  "$((end - start))" "$n" "$crowds" "$jobs" > "$out_root/wall_seconds.json"
# Pooled summaries and paired comparisons (safewalk-eval pool / compare).
complete() {  # every folder holds an evaluation
  for f in "$@"; do [ -f "$f/summary.json" ] || return 1; done
}
rm -rf "$out_root/pooled" "$out_root/paired"
mkdir -p "$out_root/paired"
for strategy in $strategies; do
  for cell in $cells; do
    name=${strategy}_dp${cell%%:*}_dv${cell##*:}
    folders=()
    for seed in $seeds; do folders+=("$out_root/seed$seed/$name"); done
    complete "${folders[@]}" || continue
    "$eval_bin" pool --out "$out_root/pooled/$name" "${folders[@]}" > /dev/null
  done
done
for pair in mitigation:emergency_stop deferrable_stop:emergency_stop mitigation_relaxed:mitigation; do
  a=${pair%%:*}
  b=${pair##*:}
  case " $strategies " in *" $a "*) ;; *) continue;; esac
  case " $strategies " in *" $b "*) ;; *) continue;; esac
  for cell in $cells; do
    dp=${cell%%:*}
    dv=${cell##*:}
    a_dirs=()
    b_dirs=()
    for seed in $seeds; do
      a_dirs+=("$out_root/seed$seed/${a}_dp${dp}_dv${dv}")
      b_dirs+=("$out_root/seed$seed/${b}_dp${dp}_dv${dv}")
      complete "${a_dirs[-1]}" "${b_dirs[-1]}" || continue
      "$eval_bin" compare --out "$out_root/paired/${a}_vs_${b}_dp${dp}_dv${dv}_seed$seed.json" \
        --a "${a_dirs[-1]}" --b "${b_dirs[-1]}" > /dev/null
    done
    complete "${a_dirs[@]}" "${b_dirs[@]}" || continue
    "$eval_bin" compare --out "$out_root/paired/${a}_vs_${b}_dp${dp}_dv${dv}_pooled.json" \
      --a "${a_dirs[@]}" --b "${b_dirs[@]}" > /dev/null
  done
done
/usr/bin/python3 scripts/results.py tables "$out_root" "$md" "$note"
