#!/usr/bin/env bash
# Instructions per controller sample of a simulator run, under callgrind (noise-free): the
# difference between a run of END2 and one of END1 seconds, divided by the samples in between,
# cancels start-up and the take-off transient; only quadsim::run::simulate is counted (no file output). Broken down into the inclusive cost of
# Controller::step (the outermost quad_controller function named step*) and Plant::advance;
# the rest is the loop (reference jet, checks, metrics).
# Usage: bench/scripts/callgrind_run.sh [SCENARIO] [--set KEY=VALUE ...]
#   default scenario scenarios/fb_nominal.toml; END1 = 6 s, END2 = 10 s (on the helix), Ts = 1e-4.
#   QUADSIM_BIN=path: profile that quadsim binary (e.g. main's, built elsewhere) instead of
#   building this tree's.
set -euo pipefail
scenario="${1:-scenarios/fb_nominal.toml}"
shift || true
target="${CARGO_TARGET_DIR:-target}"
if [ -n "${QUADSIM_BIN:-}" ]; then
  bin="$QUADSIM_BIN"
else
  cargo build --release -p quadsim-cli >/dev/null 2>&1
  bin="$target/release/quadsim"
fi
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
profile() { # END [--set KEY=VALUE ...] -> writes $out/cg.END
  local end="$1"
  shift
  valgrind --tool=callgrind --callgrind-out-file="$out/cg.$end" "$bin" run "$scenario" "$@" \
    --set "simulation.end_time=$end" --set metrics.skip=0 --out "$out/run.$end" >/dev/null 2>&1
}
end1=6; end2=10
profile "$end1" "$@"
profile "$end2" "$@"
# Inclusive Ir of the functions whose name matches $2 in profile $1.
inclusive() {
  callgrind_annotate --inclusive=yes "$out/cg.$1" 2>/dev/null \
    | awk -v pat="$2" '$0 ~ pat { gsub(",", "", $1); print $1; exit }'
}
samples=$(( (end2 - end1) * 10000 ))
# (A function the optimizer inlined has no entry of its own: said, not an arithmetic error.)
per_sample() {
  if [ -z "$1" ] || [ -z "$2" ]; then echo "inlined (no entry in the profile)"; else echo $(( ($2 - $1) / samples )); fi
}
echo "scenario $scenario $*"
echo "run::simulate per sample:    $(per_sample "$(inclusive $end1 'run::simulate')" "$(inclusive $end2 'run::simulate')")"
echo "Controller::step per sample: $(per_sample "$(inclusive $end1 'quad_controller::.*::step')" "$(inclusive $end2 'quad_controller::.*::step')")"
echo "Plant::advance per sample:   $(per_sample "$(inclusive $end1 'Plant>::advance|Plant::advance')" "$(inclusive $end2 'Plant>::advance|Plant::advance')")"
