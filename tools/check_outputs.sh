#!/usr/bin/env bash
# Runs the shipped cases, the demo fit and two sensitivity studies with one
# ancfit binary and writes every output under OUT.  With a REFERENCE
# directory (an earlier OUT), compares the two bitwise, wall times apart:
#   tools/check_outputs.sh build/ancfit out/before
#   tools/check_outputs.sh build/ancfit out/after out/before
# Used to show that a refactoring changes no number.
set -euo pipefail
ANCFIT=$(realpath "${1:?usage: check_outputs.sh ANCFIT OUT [REFERENCE]}")
OUT=${2:?usage: check_outputs.sh ANCFIT OUT [REFERENCE]}
REFERENCE=${3:-}
cd "$(dirname "$0")/.."
rm -rf "$OUT"; mkdir -p "$OUT"
for case_file in experiments/osaka/*.toml experiments/fullscale/*.toml; do
  name=$(basename "$case_file" .toml)
  "$ANCFIT" simulate "$case_file" -o "$OUT/$name.csv" --summary "$OUT/$name.json" --quiet
done
"$ANCFIT" fit fits/demo.toml -o "$OUT/demo" --force --quiet --no-plots
"$ANCFIT" sensitivity fits/sensitivity_250rpm.toml --method local -o "$OUT/sens-local" --force --no-plots > /dev/null
"$ANCFIT" sensitivity fits/sensitivity_250rpm.toml --method morris --trajectories 4 -o "$OUT/sens-morris" --force --no-plots > /dev/null
# Wall times (and the time a file was written) are all that may differ.
find "$OUT" -name '*.json' -print0 | while IFS= read -r -d '' file; do
  python3 - "$file" <<'PY'
import json, sys
path = sys.argv[1]
def strip(v):
    if isinstance(v, dict):
        return {k: strip(x) for k, x in v.items() if 'wall' not in k and 'time_s' not in k and k != 'elapsed_s'}
    if isinstance(v, list):
        return [strip(x) for x in v]
    return v
with open(path) as f: data = json.load(f)
with open(path + '.nowall', 'w') as f: json.dump(strip(data), f, indent=1, sort_keys=True)
PY
done
if [ -n "$REFERENCE" ]; then
  status=0
  while IFS= read -r -d '' file; do
    rel=${file#"$REFERENCE"/}
    # journal.jsonl: its records follow the order runs finished on the threads.
    case "$rel" in *.json|*.md|*/plots/*|*.jsonl) continue ;; esac
    # Calibrated cases carry the time they were written in their first line.
    if ! cmp -s <(sed '/^# Calibrated by ancfit .* on /d' "$file") \
                <(sed '/^# Calibrated by ancfit .* on /d' "$OUT/$rel"); then
      echo "DIFFERS: $rel"; status=1
    fi
  done < <(find "$REFERENCE" -type f -print0)
  [ $status -eq 0 ] && echo "bitwise identical: $(find "$REFERENCE" -type f \( -name '*.csv' -o -name '*.nowall' -o -name '*.toml' \) | wc -l) files (wall times apart)"
  exit $status
fi
