#!/usr/bin/python3
"""The plot of a design result directory (`ancfit design ... -o DIR`).

    plot_design.py RESULT_DIR

Reads RESULT_DIR/design.json ("parameters": [{"name", "current_std_error"}],
"grids": [{"key", "values"}], "candidates": [{"case", "overrides": {key:
value}, "std_error": [...], "greedy_step"}], null for +inf or a failed
candidate) and writes RESULT_DIR/plots/

    predicted_se.{png,svg}  one panel per parameter: the predicted standard
                            error with the candidate run added against the
                            first grid's values, one line per case and
                            combination of the other grids' values; dashed:
                            the standard error now; circled: the greedy picks

Exit status 0 on success, 2 with a message naming the file on missing or
malformed input.  Needs Debian's python3-matplotlib; uses the Agg backend.
"""

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


class InputError(Exception):
    pass


def number(value):
    return float("nan") if value is None else float(value)


def read_design(path):
    if not os.path.isfile(path):
        raise InputError(f"{path}: file not found")
    try:
        with open(path) as f:
            design = json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}:{e.lineno}: not valid JSON ({e.msg})")
    for key in ("parameters", "grids", "candidates"):
        if key not in design:
            raise InputError(f"{path}: no \"{key}\"")
    if not design["grids"]:
        raise InputError(f"{path}: grids: expected at least one")
    return design


def plot(design, outdir):
    names = [p["name"] for p in design["parameters"]]
    keys = [g["key"] for g in design["grids"]]
    x_key = keys[0]
    groups = {}
    for c in design["candidates"]:
        other = ", ".join(f"{k}={c['overrides'][k]:g}" for k in keys[1:])
        label = c["case"] + (f" ({other})" if other else "")
        groups.setdefault(label, []).append(c)
    n = len(names)
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 2.6 * n + 0.6), sharex=True, squeeze=False)
    for j, name in enumerate(names):
        ax = axes[j][0]
        for label, members in groups.items():
            members = sorted(members, key=lambda c: c["overrides"][x_key])
            xs = [c["overrides"][x_key] for c in members]
            ys = [number(c["std_error"][j]) for c in members]
            (line,) = ax.plot(xs, ys, marker=".", label=label)
            for c, x, y in zip(members, xs, ys):
                if c.get("greedy_step"):
                    ax.plot([x], [y], "o", mfc="none", ms=10, color=line.get_color())
                    ax.annotate(str(c["greedy_step"]), (x, y), textcoords="offset points", xytext=(6, 4))
        now = number(design["parameters"][j].get("current_std_error"))
        if math.isfinite(now):
            ax.axhline(now, ls="--", color="grey", lw=1, label="now (no new run)")
        ax.set_ylabel(f"SE {name}", fontsize=8)
        ax.grid(True, alpha=0.3)
        if j == 0:
            ax.set_title(f"predicted standard error with one more run ({design.get('method', '')})")
            if len(groups) <= 12:
                ax.legend(fontsize=7)
    axes[-1][0].set_xlabel(x_key)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(outdir, f"predicted_se.{ext}"), dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot a design result directory (predicted standard errors).")
    ap.add_argument("result_dir", help="directory with design.json")
    args = ap.parse_args(argv)
    prog = os.path.basename(sys.argv[0]) or "plot_design.py"
    try:
        design = read_design(os.path.join(args.result_dir, "design.json"))
        outdir = os.path.join(args.result_dir, "plots")
        os.makedirs(outdir, exist_ok=True)
        plot(design, outdir)
    except (InputError, OSError, KeyError, TypeError, ValueError) as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    print(f"{prog}: wrote {os.path.join(args.result_dir, 'plots')}/predicted_se.{{png,svg}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
