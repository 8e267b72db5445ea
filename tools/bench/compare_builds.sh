#!/bin/bash
# Two builds of ancfit side by side in one run, interleaved so that both see
# the same machine load: the element kernel (bench_element_kernel), the
# 30-element tank solve cold and warm (bench_tank_solve), and the whole
# `ancfit simulate` process (median of 7), with the ratio new / old.
#   tools/bench/compare_builds.sh OLD_BUILD_DIR NEW_BUILD_DIR [rounds]
# (e.g. a worktree of the earlier commit built with
#  cmake --build OLD --target ancfit bench_element_kernel bench_tank_solve)
set -eu
old=${1:?usage: compare_builds.sh OLD_BUILD NEW_BUILD [rounds]}
new=${2:?usage: compare_builds.sh OLD_BUILD NEW_BUILD [rounds]}
rounds=${3:-3}
root=$(cd "$(dirname "$0")/../.." && pwd)
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for r in $(seq "$rounds"); do
  for b in old new; do
    dir=$old; [ $b = new ] && dir=$new
    "$dir/bench_element_kernel" 2000 >> "$out/kernel.$b"
    "$dir/bench_tank_solve" 15 >> "$out/tank.$b"
    for i in 1 2 3 4 5 6 7; do
      start=$(date +%s%N)
      "$dir/ancfit" simulate "$root/experiments/osaka/table52_250rpm.toml" -o "$out/p.csv" --force --quiet > /dev/null
      echo $(( ($(date +%s%N) - start) / 1000 )) >> "$out/process.$b"  # us
    done
  done
done
python3 - "$out" <<'PY'
import sys, statistics
d = sys.argv[1]
def kernel(b):
    best = {}
    for line in open(f"{d}/kernel.{b}"):
        f = line.split()
        if len(f) == 5 and f[0] in ("elastic-line", "continuum"):
            key = (f[0], f[1])
            closed, points = best.get(key, (1e300, 1e300))
            best[key] = (min(closed, float(f[3])), min(points, float(f[2])))
    return best
ko, kn = kernel("old"), kernel("new")
print("element kernel, residual + Jacobian per element [us], best of the rounds")
print(f"{'element':14s} {'damping':8s} {'old':>9s} {'new':>9s} {'new/old':>8s} {'points (new build)':>19s}")
for key in ko:
    print(f"{key[0]:14s} {key[1]:8s} {ko[key][0]:9.2f} {kn[key][0]:9.2f} {kn[key][0]/ko[key][0]:8.2f} {kn[key][1]:19.2f}")
def tank(b):
    rows = {}
    for line in open(f"{d}/tank.{b}"):
        f = line.replace('|', ' ').replace('/', ' ').split()
        if len(f) == 7 and f[0] in ("linear", "turning"):
            r = rows.setdefault(f[0], [1e300, 1e300, 0, 0])
            r[0] = min(r[0], float(f[1])); r[1] = min(r[1], float(f[4])); r[2] = int(f[3]); r[3] = int(f[6])
    return rows
to, tn = tank("old"), tank("new")
print("\n30-element tank steady solve [ms], best of the rounds (iterations)")
print(f"{'update':8s} {'cold old':>14s} {'cold new':>14s} {'ratio':>6s} {'warm old':>14s} {'warm new':>14s} {'ratio':>6s}")
for u in to:
    o, n = to[u], tn[u]
    print(f"{u:8s} {o[0]:9.2f} ({o[2]:2d}) {n[0]:9.2f} ({n[2]:2d}) {n[0]/o[0]:6.2f} {o[1]:9.2f} ({o[3]:2d}) {n[1]:9.2f} ({n[3]:2d}) {n[1]/o[1]:6.2f}")
po = [float(x) for x in open(f"{d}/process.old")]; pn = [float(x) for x in open(f"{d}/process.new")]
print(f"\nwhole `ancfit simulate` process [ms], median of {len(po)}: old {1e-3*statistics.median(po):.1f}, new {1e-3*statistics.median(pn):.1f}, ratio {statistics.median(pn)/statistics.median(po):.2f}")
PY
