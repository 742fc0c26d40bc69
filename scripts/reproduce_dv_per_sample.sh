#!/usr/bin/env bash
# Tables 8.5 and 8.6 with the velocity uncertainty read per sample: the
# radius grows by D_v for every sample of the horizon, D(i) = D_robot +
# D_person + D_p + D_v i, i.e. ten times the table's D_v in m/s with
# tau = 0.1 s (docs/results.md, "Is D_v read per sample?"). A sensitivity
# test of our reading of (7.37), not our default: the planner keeps
# D_v t with t in seconds. Writes out/tables_dv_per_sample/ and
# docs/results_dv_per_sample.md.
#   scripts/reproduce_dv_per_sample.sh [CROWDS] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
SAFEWALK_TABLE_DV_SCALE=10 SAFEWALK_TABLE_OUT=out/tables_dv_per_sample \
  SAFEWALK_TABLE_MD=docs/results_dv_per_sample.md \
  SAFEWALK_TABLE_NOTE="Each run used D_v = 10 x the D_v of its row (0 / 0.5 / 1.0 m/s): the thesis's D_v read as metres per sample (tau = 0.1 s). Produced by \`scripts/reproduce_dv_per_sample.sh 100 2\`; see docs/results.md." \
  exec scripts/reproduce_tables.sh "$@"
