#!/bin/bash
# The whole-process time of `ancfit simulate` on the 250 rpm tank case (the
# command line of compare_builds.sh and docs/performance.md), of
# `ancfit --version` and of `ancfit fit --help`, for two builds interleaved
# run by run (old, new, new, old, ...) so that both see the same machine
# load; median, quartiles and minimum of N runs each, and the ratio of the
# medians (docs/performance.md, "Start-up").
#   tools/bench/compare_startup.sh OLD_BUILD_DIR NEW_BUILD_DIR [runs]
# (the old build needs only its `ancfit` target).  Each time is from the
# spawn to the exit of the process (python's posix_spawn + waitpid, no
# shell), so it includes the dynamic loader and the static initializers.
set -eu
old=${1:?usage: compare_startup.sh OLD_BUILD NEW_BUILD [runs]}
new=${2:?usage: compare_startup.sh OLD_BUILD NEW_BUILD [runs]}
runs=${3:-7}
root=$(cd "$(dirname "$0")/../.." && pwd)
python3 - "$old/ancfit" "$new/ancfit" "$runs" "$root/experiments/osaka/table52_250rpm.toml" <<'PY'
import os, statistics, sys, tempfile, time

old, new, runs, case = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
out = tempfile.mkdtemp()
commands = {
    "simulate": lambda b: [b, "simulate", case, "-o", f"{out}/p.csv", "--force", "--quiet"],
    "--version": lambda b: [b, "--version"],
    # A command that needs Ceres: in the new build ancfit starts, then
    # becomes ancfit-calibrate (execv), so this shows what the hand-over costs.
    "fit --help": lambda b: [b, "fit", "--help"],
}
devnull = os.open(os.devnull, os.O_WRONLY)

def run(argv):
    start = time.perf_counter()
    pid = os.posix_spawn(argv[0], argv, os.environ,
                         file_actions=[(os.POSIX_SPAWN_DUP2, devnull, 1)])
    _, status = os.waitpid(pid, 0)
    elapsed = time.perf_counter() - start
    if os.waitstatus_to_exitcode(status) != 0:
        sys.exit(f"{' '.join(argv)}: exit status {os.waitstatus_to_exitcode(status)}")
    return 1e3 * elapsed

times = {(c, b): [] for c in commands for b in ("old", "new")}
for name, argv in commands.items():
    run(argv(old)); run(argv(new))  # warm the page cache
    for i in range(runs):
        order = ("old", "new") if i % 2 == 0 else ("new", "old")
        for b in order:
            times[(name, b)].append(run(argv(old if b == "old" else new)))

def describe(t):
    q = statistics.quantiles(t, n=4) if len(t) > 1 else [t[0]] * 3
    return f"{statistics.median(t):7.1f} ({q[0]:.1f}-{q[2]:.1f}, min {min(t):.1f})"

print(f"whole process [ms], median (quartiles, minimum) of {runs} runs, interleaved")
print(f"  old: {old}\n  new: {new}")
print(f"{'command':11s} {'old':>28s} {'new':>28s} {'new/old':>8s}")
for name in commands:
    o, n = times[(name, "old")], times[(name, "new")]
    print(f"{name:11s} {describe(o):>28s} {describe(n):>28s} {statistics.median(n) / statistics.median(o):8.2f}")
PY
