#!/usr/bin/env bash
# Runs every fuzz target of BUILD (the checked build, `make build-sanitize`:
# clang with -DANCFIT_FUZZ=ON) for SECONDS each, seeded from the shipped files
# and the checked-in corpus (tests/fuzz/corpus/<target>/):
#   tools/run_fuzzers.sh build-sanitize 60
# A finding (crash, sanitizer report, leak aside, or an input taking over 1 s)
# stops that target, leaves the input in BUILD/fuzz-findings/ and makes the
# script exit 1.  New interesting inputs accumulate in BUILD/fuzz-corpus/.
set -euo pipefail
BUILD=$(realpath "${1:?usage: run_fuzzers.sh BUILD SECONDS}")
SECONDS_EACH=${2:?usage: run_fuzzers.sh BUILD SECONDS}
cd "$(dirname "$0")/.."
# Shipped files of each reader's kind; the journals, chains and raw tracks
# have none shipped and start from the checked-in corpus alone.
declare -A seeds=(
  [fuzz_case_reader]="experiments/osaka experiments/fullscale"
  [fuzz_fit_reader]="fits"
  [fuzz_fit_problem]="fits"
  [fuzz_tank_run]="experiments/osaka/runs"
  [fuzz_force_table]="experiments/tables"
  [fuzz_material_test]="experiments/materials"
  [fuzz_journal]=""
  [fuzz_posterior_samples]=""
  [fuzz_tracks]=""
)
mkdir -p "$BUILD/fuzz-findings"
status=0
targets=(fuzz_case_reader fuzz_fit_reader fuzz_fit_problem fuzz_tank_run fuzz_force_table fuzz_material_test
  fuzz_journal fuzz_posterior_samples fuzz_tracks)
for target in "${targets[@]}"; do
  corpus="$BUILD/fuzz-corpus/$target"
  mkdir -p "$corpus"
  # libFuzzer reads every file of a seed directory; keep to the readers' own kinds.
  seed_dir="$BUILD/fuzz-seeds/$target"
  rm -rf "$seed_dir"; mkdir -p "$seed_dir"
  for dir in ${seeds[$target]}; do
    find "$dir" -maxdepth 1 -type f \( -name '*.toml' -o -name '*.csv' \) -exec cp {} "$seed_dir/" \;
  done
  cp tests/fuzz/corpus/"$target"/* "$seed_dir/"
  echo "== $target: ${SECONDS_EACH} s, $(ls "$seed_dir" | wc -l) seeds"
  if ! ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
      "$BUILD/$target" -max_total_time="$SECONDS_EACH" -timeout=1 -rss_limit_mb=2048 \
      -max_len=65536 -print_final_stats=1 -artifact_prefix="$BUILD/fuzz-findings/$target-" \
      "$corpus" "$seed_dir" > "$BUILD/fuzz-$target.log" 2>&1; then
    echo "   FINDING: see $BUILD/fuzz-$target.log and $BUILD/fuzz-findings/"
    tail -30 "$BUILD/fuzz-$target.log"
    status=1
  else
    grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb" "$BUILD/fuzz-$target.log" | sed 's/^/   /'
  fi
done
exit $status
