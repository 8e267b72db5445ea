#!/usr/bin/python3
"""Plots of a posterior result directory (`ancfit posterior`).

    plot_posterior.py RESULT_DIR

Reads RESULT_DIR/chains.csv (header iteration,walker,log_posterior,<labels>;
the samples after burn-in), RESULT_DIR/posterior.json ("parameters": [{"label",
"mean", "credible95", "linearized": {"estimate", "std_error"}}]) and
RESULT_DIR/predictive.csv (case, z, x_measured, y_measured, sigma_x, sigma_y,
x_model_q025, x_model_q50, x_model_q975, y_model_..., x_predictive_q025,
x_predictive_q975, y_predictive_...).  Writes RESULT_DIR/plots/

    corner.{png,svg}       the corner plot: each parameter's histogram on the
                           diagonal (posterior mean, 95 % credible interval
                           dashed, the linearized normal density in red),
                           the pairs' samples below it
    predictive.{png,svg}   one panel per case, in the style of plot_fit.py:
                           x and y against depth (depth down), markers =
                           measured (+-sigma bars), line = posterior median of
                           the model, dark band = 95 % of the model, light
                           band = 95 % predictive (model + noise); the
                           second row the same about the posterior median,
                           in mm, where the bands are visible
    trace.{png,svg}        each parameter against the iteration, every walker

Exit status 0 on success, 2 with a message naming the file (and line) on
missing or malformed input.  Needs Debian's python3-matplotlib.
"""

import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


class InputError(Exception):
    pass


def read_csv(path, required):
    if not os.path.isfile(path):
        raise InputError(f"{path}: file not found")
    with open(path, newline="") as f:
        rows = list(csv.reader(line for line in f if line.strip() and not line.startswith("#")))
    if not rows:
        raise InputError(f"{path}: no header line")
    header = [h.strip() for h in rows[0]]
    missing = [c for c in required if c not in header]
    if missing:
        raise InputError(f"{path}:1: missing column(s) {', '.join(missing)}")
    return header, rows[1:]


def numbers(path, header, rows, skip=()):
    data = {h: [] for h in header if h not in skip}
    for lineno, row in enumerate(rows, start=2):
        if len(row) != len(header):
            raise InputError(f"{path}:{lineno}: {len(row)} fields, header has {len(header)}")
        for h, text in zip(header, row):
            if h in skip:
                continue
            try:
                data[h].append(float(text))
            except ValueError:
                raise InputError(f"{path}:{lineno}: {h}: expected a number, got '{text}'")
    return {h: np.array(v) for h, v in data.items()}


def save(fig, directory, name):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(directory, f"{name}.{ext}"), dpi=120)
    plt.close(fig)


def corner(chains, labels, summary, out):
    p = len(labels)
    fig, axes = plt.subplots(p, p, figsize=(2.6 * p + 1, 2.6 * p + 1), squeeze=False)
    lin = [s.get("linearized", {}) for s in summary]
    for i in range(p):
        for j in range(p):
            ax = axes[i][j]
            if j > i:
                ax.axis("off")
                continue
            x = chains[labels[j]]
            if i == j:
                ax.hist(x, bins=40, density=True, color="0.6")
                s = summary[i]
                ax.axvline(s["mean"], color="k")
                for c in s["credible95"] or []:
                    if c is not None:
                        ax.axvline(c, color="k", ls="--")
                e, se = lin[i].get("estimate"), lin[i].get("std_error")
                if e is not None and se:
                    grid = np.linspace(x.min(), x.max(), 200)
                    ax.plot(grid, np.exp(-0.5 * ((grid - e) / se) ** 2) / (se * math.sqrt(2 * math.pi)), "r")
                ax.set_yticks([])
            else:
                y = chains[labels[i]]
                ax.plot(x, y, ",", color="0.3", alpha=0.3)
            if i == p - 1:
                ax.set_xlabel(labels[j], fontsize=8)
            if j == 0 and i > 0:
                ax.set_ylabel(labels[i], fontsize=8)
            ax.tick_params(labelsize=7)
    fig.suptitle("posterior (grey), linearized (red)")
    fig.tight_layout()
    save(fig, out, "corner")


def trace(path, labels, out):
    header, rows = read_csv(path, ["iteration", "walker"])
    d = numbers(path, header, rows)
    fig, axes = plt.subplots(len(labels), 1, figsize=(8, 1.8 * len(labels) + 0.5), squeeze=False, sharex=True)
    walkers = np.unique(d["walker"])
    for ax, label in zip(axes[:, 0], labels):
        for w in walkers:
            m = d["walker"] == w
            ax.plot(d["iteration"][m], d[label][m], lw=0.4)
        ax.set_ylabel(label, fontsize=8)
    axes[-1, 0].set_xlabel("iteration")
    fig.tight_layout()
    save(fig, out, "trace")


def predictive(path, out):
    required = ["case", "z", "x_measured", "y_measured", "sigma_x", "sigma_y", "x_model_q025", "x_model_q50",
                "x_model_q975", "y_model_q025", "y_model_q50", "y_model_q975", "x_predictive_q025",
                "x_predictive_q975", "y_predictive_q025", "y_predictive_q975"]
    header, rows = read_csv(path, required)
    if not rows:
        return
    cases = []
    for r in rows:
        if r[header.index("case")] not in cases:
            cases.append(r[header.index("case")])
    d = numbers(path, header, rows, skip=("case",))
    names = np.array([r[header.index("case")] for r in rows])
    # Row 1 the profiles; row 2 the same about the posterior median, in mm:
    # at profile scale (cm) the bands (tenths of a mm) are too thin to see.
    fig, axes = plt.subplots(2, len(cases), figsize=(4.5 * len(cases), 10), squeeze=False)
    for column, case in enumerate(cases):
        m = names == case
        z = d["z"][m]
        order = np.argsort(z)
        ax, about = axes[0][column], axes[1][column]
        for coordinate, colour in (("x", "C0"), ("y", "C1")):
            q = lambda name: d[f"{coordinate}_{name}"][m][order]  # noqa: E731
            median = q("model_q50")
            ax.fill_betweenx(z[order], q("predictive_q025"), q("predictive_q975"), color=colour, alpha=0.15,
                             label=f"{coordinate}: 95 % predictive")
            ax.fill_betweenx(z[order], q("model_q025"), q("model_q975"), color=colour, alpha=0.4,
                             label=f"{coordinate}: 95 % of the model")
            ax.plot(median, z[order], color=colour, lw=1, label=f"{coordinate}: posterior median")
            ax.errorbar(d[f"{coordinate}_measured"][m], z, xerr=d[f"sigma_{coordinate}"][m], fmt="o", ms=3,
                        color=colour, mfc="none", label=f"{coordinate} measured")
            mm = lambda values: 1000.0 * (values - median)  # noqa: E731
            about.fill_betweenx(z[order], mm(q("predictive_q025")), mm(q("predictive_q975")), color=colour,
                                alpha=0.15, label=f"{coordinate}: 95 % predictive")
            about.fill_betweenx(z[order], mm(q("model_q025")), mm(q("model_q975")), color=colour, alpha=0.4,
                                label=f"{coordinate}: 95 % of the model")
            about.errorbar(mm(q("measured")), z[order], xerr=1000.0 * d[f"sigma_{coordinate}"][m][order], fmt="o",
                           ms=3, color=colour, mfc="none", label=f"{coordinate} measured")
        for a in (ax, about):
            a.invert_yaxis()
            a.set_ylabel("z (m)")
            a.grid(True, lw=0.3)
        ax.set_title(case)
        ax.set_xlabel("x, y (m)")
        about.axvline(0.0, color="0.3", lw=0.8)
        about.set_xlabel("x, y minus the posterior median (mm)")
    axes[0][0].legend(fontsize=7)
    axes[1][0].legend(fontsize=7)
    fig.tight_layout()
    save(fig, out, "predictive")


def main(argv):
    if len(argv) != 2:
        print("usage: plot_posterior.py RESULT_DIR", file=sys.stderr)
        return 2
    directory = argv[1]
    try:
        json_path = os.path.join(directory, "posterior.json")
        if not os.path.isfile(json_path):
            raise InputError(f"{json_path}: file not found")
        try:
            with open(json_path) as f:
                result = json.load(f)
        except json.JSONDecodeError as e:
            raise InputError(f"{json_path}:{e.lineno}: {e.msg}")
        summary = result.get("parameters", [])
        labels = [s["label"] for s in summary]
        chains_path = os.path.join(directory, "chains.csv")
        header, rows = read_csv(chains_path, ["iteration", "walker", "log_posterior"] + labels)
        out = os.path.join(directory, "plots")
        os.makedirs(out, exist_ok=True)
        if rows:
            chains = numbers(chains_path, header, rows)
            corner(chains, labels, summary, out)
            trace(chains_path, labels, out)
        predictive(os.path.join(directory, "predictive.csv"), out)
    except InputError as e:
        print(f"plot_posterior.py: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
