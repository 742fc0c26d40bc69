#!/usr/bin/env bash
# The mitigation column of table 8.6 (a) with the uncertainty margin in
# levels of its own (crowd.split_uncertainty: true, an extension of
# Hierarchy 3; docs/results.md). Writes out/tables_split/ and
# docs/results_split_uncertainty.md.
#   scripts/reproduce_split_uncertainty.sh [CROWDS] [JOBS]
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p out/tables_split
config=out/tables_split/server_split_uncertainty.yaml
sed 's/^\(  split_uncertainty:\) false/\1 true/' config/server.yaml > "$config"
grep -q '^  split_uncertainty: true' "$config" || { echo "reproduce_split_uncertainty: no crowd.split_uncertainty key in config/server.yaml" >&2; exit 1; }
SAFEWALK_TABLE_CONFIG="$config" SAFEWALK_TABLE_STRATEGIES=mitigation SAFEWALK_TABLE_OUT=out/tables_split \
  SAFEWALK_TABLE_MD=docs/results_split_uncertainty.md exec scripts/reproduce_tables.sh "$@"
