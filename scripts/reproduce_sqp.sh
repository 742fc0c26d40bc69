#!/usr/bin/env bash
# Reproduces the thesis's section 8.3 (variable step duration and rotation,
# Safe SQP; figures 8.2-8.7, tables 8.7-8.9) and writes docs/results_sqp.md
# and docs/figures/fig_8_2.png ... fig_8_7.png:
#   figure 8.2   config/scenarios/fast_crowd.yaml with config/tables/8.7.yaml and
#                with the same configuration at fixed timing (both intervals 0), one
#                run each over DDS (safewalk-server + safewalk-sim), and the failure
#                rates of both on safewalk-eval's crowds of 16 people at 1.5 m/s, the
#                same crowds, pooled over the seeds, compared crowd by crowd;
#   figure 8.3   turning_crowd.yaml with 8.8.yaml;
#   figures 8.4-8.7  sqp_walk.yaml and sqp_crowd.yaml with 8.9.yaml, sqp.method safe
#                and line_search;
#   tables 8.5/8.6  scripts/reproduce_tables.sh with 8.9.yaml at zero width (fixed timing) and with 8.9.yaml
#                (Safe SQP), on the same crowds, compared cell by cell.
# Derived configurations (one key changed) are the effective configuration of
# `safewalk-server --config FILE --print-config` with that key rewritten, in DIR/configs/.
#
#   scripts/reproduce_sqp.sh [--check] [CROWDS] [JOBS]   (default 100 crowds, 2 jobs)
#   --check                        everything on CHECK_CROWDS crowds of CHECK_DURATION s, one seed,
#                                  one table cell and strategy, outputs in DIR (about a minute;
#                                  also SAFEWALK_SQP_CHECK=1)
#   SAFEWALK_SQP_SEEDS="1 2"       the evaluations' seeds (default "1 2 3"; --check: "1")
#   SAFEWALK_SQP_OUT=DIR           output folder (default out/sqp; --check: out/sqp-check)
#   SAFEWALK_SQP_MD=FILE           the markdown (default docs/results_sqp.md; --check: DIR/results_sqp.md)
#   SAFEWALK_SQP_FIGURES=DIR       the figures (default docs/figures; --check: DIR/figures)
#   SAFEWALK_SQP_TABLE_CELLS="DP:DV ..."  tables 8.5/8.6 settings (default "0:0 0.15:0.10")
#   SAFEWALK_SQP_TABLE_STRATEGIES="..."   (default the four strategies of the tables)
#   SAFEWALK_SQP_RESUME=1          keep the runs and evaluations already complete
#   SAFEWALK_SQP_DOMAIN=N          DDS domain of the figure runs (default 43)
#   SAFEWALK_SQP_TABLES=DIR        where 8.7.yaml, 8.8.yaml, 8.9.yaml are (default config/tables)
#   SAFEWALK_SQP_SCENARIOS=DIR     where the four scenarios are (default config/scenarios)
#   SAFEWALK_BUILD_DIR=DIR         the build with bin/safewalk-{eval,sim,server} (default build)
# Exit 0 done, 1 a failure (one line naming it), 2 bad usage, SKIP_CODE (77) when
# the configuration reader refuses a non-zero step interval as "not supported
# yet" (a build whose planner keeps the step timing fixed): nothing to reproduce.
set -euo pipefail
cd "$(dirname "$0")/.."
SKIP_CODE=77           # ctest's SKIP_RETURN_CODE convention (automake's "skipped")
CHECK_CROWDS=2         # --check: crowds per evaluation
CHECK_DURATION=3       # s: --check: every run's duration
DEFAULT_DOMAIN=43      # the demo uses 42
MIN_RATE_CROWDS=20     # crowds per arm of the failure rates: fewer give intervals too wide to tell the timings apart
FAST_CROWD_PERSONS=16  # table 8.7: M
FAST_CROWD_SPEED=1.5   # m/s: table 8.7, people along -x
FAST_CROWD_LATERAL=0.4 # m/s: table 8.7, lateral speeds N(0, 0.4)
check=${SAFEWALK_SQP_CHECK:-0}
if [ "${1:-}" = "--check" ]; then check=1; shift; fi
case "${1:-100}${2:-2}" in *[!0-9]*) echo "reproduce_sqp: usage: scripts/reproduce_sqp.sh [--check] [CROWDS] [JOBS]" >&2; exit 2;; esac
crowds=${1:-100}
jobs=${2:-2}
build=${SAFEWALK_BUILD_DIR:-build}
eval_bin=$build/bin/safewalk-eval
sim_bin=$build/bin/safewalk-sim
server_bin=$build/bin/safewalk-server
python=/usr/bin/python3
[ -x "$python" ] || python=$(command -v python3)
tables=${SAFEWALK_SQP_TABLES:-config/tables}
scenarios=${SAFEWALK_SQP_SCENARIOS:-config/scenarios}
seeds=${SAFEWALK_SQP_SEEDS:-1 2 3}
resume=${SAFEWALK_SQP_RESUME:-0}
domain=${SAFEWALK_SQP_DOMAIN:-$DEFAULT_DOMAIN}
cells=${SAFEWALK_SQP_TABLE_CELLS:-0:0 0.15:0.10}
strategies=${SAFEWALK_SQP_TABLE_STRATEGIES:-emergency_stop deferrable_stop mitigation mitigation_relaxed}
duration_flag=()
if [ "$check" != 0 ]; then
  crowds=$CHECK_CROWDS
  out_root=${SAFEWALK_SQP_OUT:-out/sqp-check}
  md=${SAFEWALK_SQP_MD:-$out_root/results_sqp.md}
  figures=${SAFEWALK_SQP_FIGURES:-$out_root/figures}
  seeds=${SAFEWALK_SQP_SEEDS:-1}
  cells=${SAFEWALK_SQP_TABLE_CELLS:-0.15:0.10}
  strategies=${SAFEWALK_SQP_TABLE_STRATEGIES:-mitigation}
  duration_flag=(--duration "$CHECK_DURATION")
else
  [ "$crowds" -ge "$MIN_RATE_CROWDS" ] || { echo "reproduce_sqp: CROWDS: at least $MIN_RATE_CROWDS crowds per rate, got $crowds (--check for a quick run)" >&2; exit 2; }
  out_root=${SAFEWALK_SQP_OUT:-out/sqp}
  md=${SAFEWALK_SQP_MD:-docs/results_sqp.md}
  figures=${SAFEWALK_SQP_FIGURES:-docs/figures}
fi
fail() { echo "reproduce_sqp: $*" >&2; exit 1; }
for b in "$eval_bin" "$sim_bin" "$server_bin"; do
  [ -x "$b" ] || fail "$b not built (run scripts/bootstrap)"
done
for seed in $seeds; do
  case "$seed" in ''|*[!0-9]*) echo "reproduce_sqp: SAFEWALK_SQP_SEEDS: '$seed' is not a seed" >&2; exit 2;; esac
done
mkdir -p "$out_root/configs" "$out_root/runs" "$figures"
if [ -z "${SAFEWALK_SQP_DOMAIN:-}" ]; then
  # the default domain is claimed as the DDS tests claim theirs (tests/support/private_domain.hpp);
  # a caller that sets SAFEWALK_SQP_DOMAIN holds its own claim
  exec 9> "/tmp/safewalk-dds-domain-$domain.lock"
  flock -n 9 || fail "DDS domain $domain is held by another process: set SAFEWALK_SQP_DOMAIN"
fi
start=$(date +%s)

# ---- configurations ------------------------------------------------------------
# print_config FILE OUT: the effective configuration; a refused non-zero
# interval ("not supported yet") skips the whole reproduction.
print_config() {
  if ! "$server_bin" --config "$1" --print-config > "$2" 2> "$2.err"; then
    if grep -q "not supported yet" "$2.err"; then
      echo "reproduce_sqp: skipped: this build refuses variable step timing: $(head -1 "$2.err")"
      exit "$SKIP_CODE"
    fi
    fail "$1: $(head -1 "$2.err")"
  fi
  rm -f "$2.err"
}
# The printed configuration's layout: "section:" at column 0, "  key: value" below it.
# awk_key_line: the awk condition of SECTION.KEY's line (variables sec and key).
awk_key_line='/^[^ #][^:]*:/ { cur = $0; sub(/:.*/, "", cur) } cur == sec && $0 ~ ("^  " key ":")'
# cfg_get FILE SECTION.KEY: a value of a printed configuration.
cfg_get() {
  awk -v sec="${2%%.*}" -v key="${2#*.}" \
    "$awk_key_line"' { v = $0; sub(/^[^:]*: */, "", v); sub(/ *#.*/, "", v); print v; exit }' "$1"
}
# derive BASE OUT SECTION.KEY VALUE ...: BASE (printed) with the keys rewritten, checked by the reader.
derive() {
  local base=$1 out=$2 tmp
  shift 2
  cp "$base" "$out.tmp"
  while [ $# -ge 2 ]; do
    tmp=$out.tmp2
    awk -v sec="${1%%.*}" -v key="${1#*.}" -v val="$2" \
      "$awk_key_line"' { print "  " key ": " val; found = 1; next } { print } END { if (!found) exit 3 }' \
      "$out.tmp" > "$tmp" || fail "$base has no key $1"
    mv "$tmp" "$out.tmp"
    shift 2
  done
  print_config "$out.tmp" "$out"
  rm -f "$out.tmp"
}
for t in 8.7 8.8 8.9; do
  [ -f "$tables/$t.yaml" ] || fail "no configuration $tables/$t.yaml (table $t)"
  print_config "$tables/$t.yaml" "$out_root/configs/$t.yaml"
done
print_config config/server.yaml "$out_root/configs/server.yaml"
c87=$out_root/configs/8.7.yaml
c87_fixed=$out_root/configs/8.7-fixed_timing.yaml
c88=$out_root/configs/8.8.yaml
c89_safe=$out_root/configs/8.9-sqp.method_safe.yaml
c89_ls=$out_root/configs/8.9-sqp.method_line_search.yaml
c89_fixed=$out_root/configs/8.9-fixed_timing.yaml
derive "$c87" "$c87_fixed" mpc.step_duration_interval 0 mpc.step_rotation_interval 0
derive "$out_root/configs/8.9.yaml" "$c89_safe" sqp.method safe
derive "$out_root/configs/8.9.yaml" "$c89_fixed" mpc.step_duration_interval 0 mpc.step_rotation_interval 0
# The line-search baseline (Algorithm 2, figures 8.5 and 8.7).
derive "$out_root/configs/8.9.yaml" "$c89_ls" sqp.method line_search
[ "$(cfg_get "$c89_ls" sqp.method)" = line_search ] || fail "$c89_ls: sqp.method did not take"
[ "$(cfg_get "$c87_fixed" mpc.step_duration_interval)" = 0 ] || fail "$c87_fixed: the interval did not take"
for s in fast_crowd turning_crowd sqp_walk sqp_crowd; do
  [ -f "$scenarios/$s.yaml" ] || fail "no scenario $scenarios/$s.yaml"
done

# ---- the figures' runs (safewalk-server and safewalk-sim in lockstep over DDS) ----
server_pid=""
stop_server() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"
    wait "$server_pid" || true
  fi
  server_pid=""
}
trap stop_server EXIT
n_runs=0
# sim_run NAME SCENARIO CONFIG: DIR/runs/NAME.jsonl
sim_run() {
  local name=$1 scenario=$scenarios/$2.yaml config=$3 log=$out_root/runs/$1.jsonl map
  if [ "$resume" != 0 ] && [ -f "$log" ] && tail -1 "$log" | grep -q '"type": *"summary"'; then
    echo "== $name: kept"
    return
  fi
  map=$("$sim_bin" --scenario "$scenario" --print-map)
  local server_args=(--config "$config" --domain "$domain")
  [ -n "$map" ] && server_args+=(--map "$map")
  echo "== $name: $(basename "$scenario") with $(basename "$config")"
  "$server_bin" "${server_args[@]}" > "$out_root/runs/$name.server.log" 2>&1 &
  server_pid=$!
  "$sim_bin" --scenario "$scenario" --config "$config" --domain "$domain" --log "$log" "${duration_flag[@]}" \
    > "$out_root/runs/$name.sim.log" 2>&1 || { stop_server; fail "$name: safewalk-sim: $(tail -1 "$out_root/runs/$name.sim.log")"; }
  stop_server
  n_runs=$((n_runs + 1))
}
sim_run fig82_variable fast_crowd "$c87"
sim_run fig82_fixed fast_crowd "$c87_fixed"
sim_run fig83 turning_crowd "$c88"
sim_run walk_safe sqp_walk "$c89_safe"
sim_run walk_line_search sqp_walk "$c89_ls"
sim_run crowd_safe sqp_crowd "$c89_safe"
sim_run crowd_line_search sqp_crowd "$c89_ls"

# ---- failure rates in table 8.7's crowd: variable against fixed timing ----------
n_evals=0
# evaluate OUT CONFIG FLAGS...: one safewalk-eval folder
evaluate() {
  local out=$1 config=$2
  shift 2
  if [ "$resume" != 0 ] && [ -f "$out/summary.json" ]; then echo "== $out: kept"; return; fi
  echo "== $out"
  "$eval_bin" --config "$config" --crowds "$crowds" --jobs "$jobs" "${duration_flag[@]}" "$@" --out "$out" \
    > "$out.log" 2>&1 || fail "safewalk-eval $out: $(tail -1 "$out.log")"
  n_evals=$((n_evals + 1))
}
horizon=$(awk -v n="$(cfg_get "$c87" mpc.horizon_samples)" -v tau="$(cfg_get "$c87" mpc.tau)" 'BEGIN { printf "%.6g", n * tau }')
crowd_flags=(--persons "$FAST_CROWD_PERSONS" --crowd-speed "$FAST_CROWD_SPEED" --horizon "$horizon"
             --fov "$(cfg_get "$c87" crowd.fov)" --dp "$(cfg_get "$c87" crowd.position_uncertainty)"
             --dv "$(cfg_get "$c87" crowd.velocity_uncertainty)")
lateral_note="lateral speeds N(0, 0.2) (safewalk-eval's generator; table 8.7 has N(0, 0.4))"
if "$eval_bin" --help 2>&1 | grep -q -- "--lateral-std"; then
  crowd_flags+=(--lateral-std "$FAST_CROWD_LATERAL")
  lateral_note="lateral speeds N(0, $FAST_CROWD_LATERAL)"
fi
mkdir -p "$out_root/rates/pooled" "$out_root/rates/paired"
a_dirs=()
b_dirs=()
for seed in $seeds; do
  mkdir -p "$out_root/rates/seed$seed"
  evaluate "$out_root/rates/seed$seed/variable" "$c87" --seed "$seed" "${crowd_flags[@]}"
  evaluate "$out_root/rates/seed$seed/fixed" "$c87_fixed" --seed "$seed" "${crowd_flags[@]}"
  a_dirs+=("$out_root/rates/seed$seed/variable")
  b_dirs+=("$out_root/rates/seed$seed/fixed")
done
"$eval_bin" pool --out "$out_root/rates/pooled/variable" "${a_dirs[@]}" > /dev/null
"$eval_bin" pool --out "$out_root/rates/pooled/fixed" "${b_dirs[@]}" > /dev/null
"$eval_bin" compare --out "$out_root/rates/paired/variable_vs_fixed.json" --a "${a_dirs[@]}" --b "${b_dirs[@]}" > /dev/null

# ---- tables 8.5/8.6: fixed timing and table 8.9's box, the same crowds ------------
table_run() {  # OUT CONFIG
  local table_duration=20  # s: the tables' runs
  [ "$check" != 0 ] && table_duration=$CHECK_DURATION
  SAFEWALK_EVAL=$eval_bin SAFEWALK_TABLE_CONFIG=$2 SAFEWALK_TABLE_OUT=$1 SAFEWALK_TABLE_MD=$1.md \
    SAFEWALK_TABLE_SEEDS=$seeds SAFEWALK_TABLE_CELLS=$cells SAFEWALK_TABLE_STRATEGIES=$strategies \
    SAFEWALK_TABLE_RESUME=$resume SAFEWALK_TABLE_DURATION=$table_duration \
    SAFEWALK_TABLE_CONTINUATION=${SAFEWALK_TABLE_CONTINUATION:-1} \
    scripts/reproduce_tables.sh "$crowds" "$jobs" > "$1.log" 2>&1 || fail "scripts/reproduce_tables.sh $1: $(tail -1 "$1.log")"
}
echo "== tables 8.5/8.6: fixed timing, table 8.9"
table_run "$out_root/tables_fixed" "$c89_fixed"  # the same configuration at zero width
table_run "$out_root/tables_8.9" "$c89_safe"
mkdir -p "$out_root/tables_paired"
for strategy in $strategies; do
  for cell in $cells; do
    name=${strategy}_dp${cell%%:*}_dv${cell##*:}
    a=()
    b=()
    for seed in $seeds; do
      a+=("$out_root/tables_8.9/seed$seed/$name")
      b+=("$out_root/tables_fixed/seed$seed/$name")
    done
    "$eval_bin" compare --out "$out_root/tables_paired/$name.json" --a "${a[@]}" --b "${b[@]}" > /dev/null
  done
done

# ---- figures and the markdown -------------------------------------------------
runs=$out_root/runs
"$python" scripts/plot_sqp.py fig82 "$runs/fig82_variable.jsonl" "$runs/fig82_fixed.jsonl" -o "$figures/fig_8_2.png"
"$python" scripts/plot_sqp.py fig83 "$runs/fig83.jsonl" -o "$figures/fig_8_3.png"
"$python" scripts/plot_sqp.py cumulative "$runs/walk_safe.jsonl" -o "$figures/fig_8_4.png"
"$python" scripts/plot_sqp.py cumulative "$runs/walk_line_search.jsonl" -o "$figures/fig_8_5.png"
"$python" scripts/plot_sqp.py cumulative "$runs/crowd_safe.jsonl" -o "$figures/fig_8_6.png"
"$python" scripts/plot_sqp.py cumulative "$runs/crowd_line_search.jsonl" -o "$figures/fig_8_7.png"
end=$(date +%s)
printf '{"crowds": %d, "jobs": %d, "seeds": "%s", "check": %s, "lateral": "%s"}\n' "$crowds" "$jobs" "$seeds" \
  "$([ "$check" != 0 ] && echo true || echo false)" "$lateral_note" > "$out_root/params.json"
[ $((n_runs + n_evals)) -eq 0 ] || printf '{"seconds": %d, "runs": %d, "evaluations": %d, "jobs": %d}\n' \
  "$((end - start))" "$n_runs" "$n_evals" "$jobs" > "$out_root/wall_seconds.json"
mkdir -p "$(dirname "$md")"
"$python" scripts/plot_sqp.py report "$out_root" "$md" \
  --figures "$(realpath -m --relative-to="$(dirname "$md")" "$figures")"
echo "reproduce_sqp: $((end - start)) s wall clock for $n_runs runs and $n_evals evaluations (+ tables) with --jobs $jobs"
