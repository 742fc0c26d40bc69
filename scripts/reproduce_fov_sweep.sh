#!/usr/bin/env bash
# Reproduces thesis figure 8.1 (section 8.2, table 8.3 without uncertainty):
# failure rate and median anticipation time against the field of view, for
# the crowd speeds and horizons of table 8.3, M = 16 people, emergency stop.
# Writes out/fov_sweep/H<h>_v<v>_fov<r>/ and docs/figures/fig_8_1.png.
#   scripts/reproduce_fov_sweep.sh [CROWDS] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
crowds=${1:-100}
jobs=${2:-2}
eval_bin=${SAFEWALK_EVAL:-build/bin/safewalk-eval}
[ -x "$eval_bin" ] || { echo "reproduce_fov_sweep: $eval_bin not built (run scripts/bootstrap)" >&2; exit 1; }
start=$(date +%s)
for h in 1.0 1.8 2.6; do
  for v in 0.25 0.5 1 1.5 2; do
    for fov in 0.5 1 2 3 4; do
      out=out/fov_sweep/H${h}_v${v}_fov${fov}
      "$eval_bin" --strategy emergency_stop --crowds "$crowds" --seed 1 --persons 16 --crowd-speed "$v" \
        --horizon "$h" --fov "$fov" --dp 0 --dv 0 --duration 20 --jobs "$jobs" --out "$out" 2>/dev/null | head -1 \
        | sed "s|^|H=$h v=$v fov=$fov: |"
    done
  done
done
end=$(date +%s)
echo "fov sweep: $((end - start)) s wall clock"
mkdir -p docs/figures
/usr/bin/python3 scripts/results.py fov out/fov_sweep docs/figures/fig_8_1.png
