#!/usr/bin/python3
"""Plot of a validation directory (ancfit validate): each held-out run
against the band the fit of the other cases predicts for it.

    plot_validation.py RESULT_DIR

Reads RESULT_DIR/predictions.csv (columns case, z, x_measured, y_measured,
x_predicted, y_predicted, x_sd, y_sd; '#' lines are comments) and writes
RESULT_DIR/plots/validation.{png,svg}: one row per held-out case, x and y
against depth (z down), the prediction with its 95 % band (+-1.96 sd)
shaded and the held-out markers on top.  Exit status 0 on success, 2 with
a message naming the file and line on missing or malformed input.
"""

import argparse
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

COLUMNS = ["case", "z", "x_measured", "y_measured", "x_predicted", "y_predicted", "x_sd", "y_sd"]
Z95 = 1.959963984540054


class InputError(Exception):
    pass


def read_predictions(path):
    if not os.path.isfile(path):
        raise InputError(f"{path}: file not found")
    with open(path, newline="") as f:
        lines = [(i + 1, line) for i, line in enumerate(f) if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path}: no header line")
    rows = list(csv.reader([line for _, line in lines]))
    header = [h.strip() for h in rows[0]]
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise InputError(f"{path}:{lines[0][0]}: missing column(s) {', '.join(missing)}")
    col = {h: k for k, h in enumerate(header)}
    cases = {}
    for (lineno, _), row in zip(lines[1:], rows[1:]):
        if len(row) != len(header):
            raise InputError(f"{path}:{lineno}: {len(row)} fields, header has {len(header)}")
        d = cases.setdefault(row[col["case"]].strip(), {c: [] for c in COLUMNS[1:]})
        for c in COLUMNS[1:]:
            try:
                v = float(row[col[c]])
            except ValueError:
                raise InputError(f"{path}:{lineno}: column '{c}': expected a number") from None
            if not math.isfinite(v):
                raise InputError(f"{path}:{lineno}: column '{c}': not finite")
            d[c].append(v)
    if not cases:
        raise InputError(f"{path}: no data rows")
    out = {}
    for name, d in cases.items():
        arr = {c: np.asarray(v) for c, v in d.items()}
        order = np.argsort(arr["z"], kind="stable")
        out[name] = {c: v[order] for c, v in arr.items()}
    return out


def plot(cases, outdir):
    fig, axes = plt.subplots(len(cases), 2, figsize=(8, 3.2 * len(cases)), squeeze=False)
    for row, (name, d) in enumerate(cases.items()):
        for c, coordinate in enumerate(("x", "y")):
            ax = axes[row][c]
            mean, sd = d[f"{coordinate}_predicted"], d[f"{coordinate}_sd"]
            ax.fill_betweenx(d["z"], mean - Z95 * sd, mean + Z95 * sd, color="tab:blue", alpha=0.25,
                             label="95 % band (fit of the others)")
            ax.plot(mean, d["z"], color="tab:blue", label="prediction")
            ax.plot(d[f"{coordinate}_measured"], d["z"], "o", color="black", markersize=3, label="held-out run")
            ax.invert_yaxis()
            ax.set_xlabel(f"{coordinate} [m]")
            ax.set_ylabel("depth z [m]")
            ax.set_title(f"{name} held out: {coordinate}", fontsize=9)
            if row == 0 and c == 0:
                ax.legend(fontsize=7)
    fig.tight_layout()
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(outdir, f"validation.{ext}"), dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot a validation directory (held-out runs against their bands).")
    ap.add_argument("result_dir")
    args = ap.parse_args(argv)
    prog = os.path.basename(sys.argv[0]) or "plot_validation.py"
    try:
        cases = read_predictions(os.path.join(args.result_dir, "predictions.csv"))
        outdir = os.path.join(args.result_dir, "plots")
        os.makedirs(outdir, exist_ok=True)
        plot(cases, outdir)
    except (InputError, OSError) as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    print(f"{prog}: wrote {os.path.join(args.result_dir, 'plots')}/validation.{{png,svg}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
