#!/usr/bin/python3
"""Error against elements and against wall time, both elements, from the
output of `build/bench_element_convergence --tank` (docs/element.md).

    build/bench_element_convergence --tank > out/convergence.txt
    /usr/bin/python3 tools/plot_convergence.py out/convergence.txt docs/element_convergence.png
"""
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def sections(lines):
    """Rows (element, elements, |error|, time in ms) of the clamped-guided and tank tables."""
    current, rows, grading = None, {}, "1"
    for line in lines:
        if line.startswith("clamped-guided, uniform load"):
            current, grading = "clamped-guided, uniform load", "1"
        elif line.startswith("250 rpm tank case"):
            current, grading = "250 rpm tank case, max |x|", "1"
        elif not line.startswith(" "):
            current = None
        elif current and "mesh.grading" in line:
            grading = re.search(r"mesh.grading = ([0-9.]+)", line).group(1).rstrip("0").rstrip(".")
        elif current:
            parts = line.split()
            if len(parts) >= 4 and parts[1].isdigit():
                label = parts[0] + ("" if grading == "1" else f", grading {grading}")
                error = abs(float(parts[2]))
                rows.setdefault(current, {}).setdefault(label, []).append(
                    (int(parts[1]), error, float(parts[-1])))
    return rows


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        rows = sections(f.read().splitlines())
    if not rows:
        sys.exit(f"{sys.argv[1]}: no convergence tables found (expected bench_element_convergence output)")
    figure, axes = plt.subplots(len(rows), 2, figsize=(10, 4 * len(rows)), squeeze=False)
    for row, (problem, series) in enumerate(rows.items()):
        for label, points in series.items():
            points = [p for p in points if p[1] > 0]
            n = [p[0] for p in points]
            error = [p[1] for p in points]
            time = [p[2] for p in points]
            axes[row][0].loglog(n, error, "o-", label=label)
            axes[row][1].loglog(time, error, "o-", label=label)
        axes[row][0].set_xlabel("elements")
        axes[row][1].set_xlabel("wall time per solve [ms]")
        for ax in axes[row]:
            ax.set_ylabel("relative error")
            ax.set_title(problem)
            ax.grid(True, which="both", alpha=0.3)
            ax.legend()
    figure.tight_layout()
    figure.savefig(sys.argv[2], dpi=110)


if __name__ == "__main__":
    main()
