#!/usr/bin/env bash
# The evaluation beyond the thesis (docs/results_crowds.md): the four
# strategies of tables 8.5/8.6 at D_p = 0.15 m, D_v = 0.10 m/s (the headline
# setting, table 8.4's other parameters), in crowds that steer
# (inattentive, social force, ORCA; and social force with groups and
# standing people) seen by a perfect sensor and by a realistic one (noise,
# occlusion, latency), over several independent seeds.
#   scripts/reproduce_crowds.sh [CROWDS] [JOBS]       (default 100 crowds, 2 jobs)
#   SAFEWALK_CROWDS_SEEDS="1 2 3"   the seeds (default "1 2")
#   SAFEWALK_CROWDS_OUT=DIR         output folder (default out/crowds)
#   SAFEWALK_CROWDS_MD=FILE         the markdown written (default docs/results_crowds.md)
#   SAFEWALK_CROWDS_RUN=0           run nothing: pool, compare and write from what is present
#   SAFEWALK_CROWDS_RESUME=1        keep the evaluations whose summary.json exists
# Writes DIR/seed<S>/<strategy>_<crowd>_<sensor>/, DIR/pooled/..., DIR/paired/...
set -euo pipefail
cd "$(dirname "$0")/.."
crowds=${1:-100}
jobs=${2:-2}
eval_bin=${SAFEWALK_EVAL:-build/bin/safewalk-eval}
seeds=${SAFEWALK_CROWDS_SEEDS:-1 2}
out_root=${SAFEWALK_CROWDS_OUT:-out/crowds}
md=${SAFEWALK_CROWDS_MD:-docs/results_crowds.md}
run=${SAFEWALK_CROWDS_RUN:-1}
resume=${SAFEWALK_CROWDS_RESUME:-0}
strategies="emergency_stop deferrable_stop mitigation mitigation_relaxed"
# The crowds: name and safewalk-eval flags.
crowd_names="inattentive social_force orca social_groups"
crowd_flags() {
  case "$1" in
    inattentive) echo "--crowd-model inattentive" ;;
    social_force) echo "--crowd-model social_force" ;;
    orca) echo "--crowd-model orca" ;;
    social_groups) echo "--crowd-model social_force --group-sizes 6 3 1 --standing-fraction 0.1" ;;
  esac
}
# The sensors: perfect, and a realistic one (docs/perception.md): position
# noise 0.05 m and velocity noise 0.1 m/s per axis, occlusion by people
# (5 lines of sight, hidden when 60% are blocked), 0.1 s latency.
sensor_names="perfect realistic"
sensor_flags() {
  case "$1" in
    perfect) echo "" ;;
    realistic) echo "--pos-noise 0.05 --vel-noise 0.1 --occlusion all --occlusion-rays 5 --occlusion-fraction 0.6 --latency 0.1" ;;
  esac
}
[ -x "$eval_bin" ] || { echo "reproduce_crowds: $eval_bin not built (run scripts/bootstrap)" >&2; exit 1; }
for seed in $seeds; do
  case "$seed" in ''|*[!0-9]*) echo "reproduce_crowds: SAFEWALK_CROWDS_SEEDS: '$seed' is not a seed" >&2; exit 2;; esac
done
mkdir -p "$out_root"
start=$(date +%s)
n=0
if [ "$run" != 0 ]; then
  for seed in $seeds; do
    for crowd in $crowd_names; do
      for sensor in $sensor_names; do
        for strategy in $strategies; do
          out=$out_root/seed$seed/${strategy}_${crowd}_${sensor}
          if [ "$resume" != 0 ] && [ -f "$out/summary.json" ]; then continue; fi
          echo "== seed $seed $strategy $crowd $sensor -> $out"
          # shellcheck disable=SC2046
          "$eval_bin" --strategy "$strategy" --crowds "$crowds" --seed "$seed" --persons 16 --crowd-speed 0.5 \
            --horizon 1.8 --fov 4 --dp 0.15 --dv 0.10 --duration 20 --jobs "$jobs" \
            $(crowd_flags "$crowd") $(sensor_flags "$sensor") --out "$out" 2>/dev/null | tail -1
          n=$((n + 1))
        done
      done
    done
  done
fi
end=$(date +%s)
seed_dirs() { for seed in $seeds; do echo "$out_root/seed$seed/$1"; done; }
mkdir -p "$out_root/pooled" "$out_root/paired"
for crowd in $crowd_names; do
  for sensor in $sensor_names; do
    for strategy in $strategies; do
      cell=${strategy}_${crowd}_${sensor}
      # shellcheck disable=SC2046
      "$eval_bin" pool --out "$out_root/pooled/$cell" $(seed_dirs "$cell") > /dev/null
    done
    for a in mitigation deferrable_stop; do
      # shellcheck disable=SC2046
      "$eval_bin" compare --out "$out_root/paired/${a}_vs_emergency_stop_${crowd}_${sensor}.json" \
        --a $(seed_dirs "${a}_${crowd}_${sensor}") --b $(seed_dirs "emergency_stop_${crowd}_${sensor}") > /dev/null
    done
  done
  for strategy in $strategies; do
    # shellcheck disable=SC2046
    "$eval_bin" compare --out "$out_root/paired/${strategy}_realistic_vs_perfect_${crowd}.json" \
      --a $(seed_dirs "${strategy}_${crowd}_realistic") --b $(seed_dirs "${strategy}_${crowd}_perfect") > /dev/null
  done
done
for crowd in social_force orca; do  # the same generated crowds as inattentive's: paired by crowd
  for strategy in $strategies; do
    # shellcheck disable=SC2046
    "$eval_bin" compare --out "$out_root/paired/${strategy}_${crowd}_vs_inattentive_perfect.json" \
      --a $(seed_dirs "${strategy}_${crowd}_perfect") --b $(seed_dirs "${strategy}_inattentive_perfect") > /dev/null
  done
done
if [ "$run" != 0 ]; then
  printf '{"seconds": %d, "evaluations": %d, "crowds": %d, "jobs": %d}\n' "$((end - start))" "$n" "$crowds" "$jobs" \
    > "$out_root/wall_seconds.json"
fi
/usr/bin/python3 scripts/results.py crowds "$out_root" "$md"
