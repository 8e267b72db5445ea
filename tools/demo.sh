#!/usr/bin/env bash
# make demo: the project's main job on shipped data.
#  1. simulate the 250 rpm tank case (Table 5.2) and print its summary;
#  2. calibrate fy_scale, xi and NR to the three shipped synthetic tank runs
#     (fits/demo.toml) and print the estimates with their intervals.
set -euo pipefail
ANCFIT=${1:-build/ancfit}
cd "$(dirname "$0")/.."
mkdir -p out
echo "== ancfit simulate experiments/osaka/table52_250rpm.toml"
"$ANCFIT" simulate --force experiments/osaka/table52_250rpm.toml -o out/table52_250rpm.csv \
  --summary out/table52_250rpm.json --quiet
echo "   profile: out/table52_250rpm.csv, summary: out/table52_250rpm.json"
echo
echo "== ancfit fit fits/demo.toml (truth: fy_scale 1.75, xi 0.02, NR 22.5 %)"
"$ANCFIT" fit fits/demo.toml -o out/demo --force --quiet
echo "   plots: out/demo/plots/, calibrated cases: out/demo/calibrated/"
