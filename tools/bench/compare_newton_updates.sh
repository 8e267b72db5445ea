#!/bin/bash
# Every shipped case with both Newton updates (solver.newton_update): Newton
# iterations, load steps and wall time of each, and the largest difference of
# the profiles, measured in this one run.
#   tools/bench/compare_load_steps.sh [build/ancfit] [extra --set ...]
set -u
ancfit=${1:-build/ancfit}; shift || true
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
printf "%-28s | %6s %5s %8s | %6s %5s %8s | %10s\n" case iters steps "wall s" iters steps "wall s" "max |d| m"
for case in "$root"/experiments/*/*.toml; do
  name=$(basename "$case" .toml)
  for control in linear turning; do
    "$ancfit" simulate "$case" -o "$out/$name.$control.csv" --summary "$out/$name.$control.json" \
      --no-mesh-error --force -q --set solver.newton_update=$control "$@" > /dev/null 2> "$out/$name.$control.err" ||
      echo "$name $control: failed: $(tail -1 "$out/$name.$control.err")"
  done
  python3 - "$out/$name" "$name" <<'PY'
import csv, json, sys
base, name = sys.argv[1], sys.argv[2]
def load(control):
    try:
        j = json.load(open(f"{base}.{control}.json"))
        rows = list(csv.DictReader(line for line in open(f"{base}.{control}.csv") if not line.startswith('#')))
        return j, rows
    except Exception:
        return None, None
jd, rd = load("linear"); ja, ra = load("turning")
def cells(j):
    return ("%6d %5d %8.3f" % (j["iterations"], j["load_steps"], j["wall_time_s"])) if j else "%6s %5s %8s" % ("-", "-", "-")
diff = max(abs(float(a[k]) - float(d[k])) for a, d in zip(ra, rd) for k in ("x", "y", "z")) if ra and rd else float("nan")
print("%-28s | %s | %s | %10.2e" % (name, cells(jd), cells(ja), diff))
PY
done
