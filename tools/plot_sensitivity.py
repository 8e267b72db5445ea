#!/usr/bin/python3
"""Plots of a sensitivity result directory (`ancfit sensitivity ... -o DIR`).

    plot_sensitivity.py RESULT_DIR

Reads RESULT_DIR/sensitivity.json ("method" and the keys of that method, see
docs/sensitivity.md) and writes RESULT_DIR/plots/

    local:  css.{png,svg}           composite scaled sensitivity per parameter (bars)
            local_ss.{png,svg}      scaled sensitivities (p/sigma) dx/dp and dy/dp
                                    against depth, one curve per parameter
            local_outputs.{png,svg} scaled sensitivities (p/|y|) dy/dp of the outputs
    oat:    oat_<parameter>.{png,svg}  x and y against depth, one curve per swept value
                                    (the thesis' sweep families), data markers when given
            oat_outputs.{png,svg}   the outputs against each swept parameter
    morris: morris.{png,svg}        mu* against sigma per output, mu* interval as
                                    error bar, sigma/mu* = 0.1, 0.5, 1 guide lines
    sobol:  sobol.{png,svg}         S1 and ST bars with their bootstrap intervals,
                                    one panel per output

Depth z points down (increases downward), as in the thesis.  Exit status 0 on
success, 2 with a message naming the file on missing or malformed input.
Needs Debian's python3-matplotlib; uses the Agg backend (no display).
"""

import argparse
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

LABELS = {
    "max_abs_x": "max |x| [m]",
    "max_abs_y": "max |y| [m]",
    "s_at_max_abs_x": "s at max |x| [m]",
    "s_at_max_abs_y": "s at max |y| [m]",
    "bottom_z": "bottom z [m]",
    "top_force_x": "top F_x [N]",
    "top_force_y": "top F_y [N]",
    "top_force_z": "top F_z [N]",
    "misfit": "misfit",
}


class InputError(Exception):
    pass


def label(output):
    return LABELS.get(output, output)


def save(fig, outdir, stem):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(outdir, f"{stem}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)


def panel_grid(n, max_cols=3):
    ncols = min(n, max_cols)
    nrows = int(math.ceil(n / ncols))
    return nrows, ncols


def number(v):
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def need(result, path, *keys):
    for k in keys:
        if k not in result:
            raise InputError(f"{path}: missing key '{k}' for method '{result.get('method')}'")


def table(result, key, outputs, params):
    """{output: {parameter: v}} -> array outputs x parameters (NaN for null)."""
    m = np.full((len(outputs), len(params)), np.nan)
    for i, o in enumerate(outputs):
        row = result[key].get(o, {})
        for j, p in enumerate(params):
            m[i, j] = number(row.get(p))
    return m


def read_result(path):
    if not os.path.isfile(path):
        raise InputError(f"{path}: file not found")
    try:
        with open(path) as f:
            result = json.load(f)
    except json.JSONDecodeError as e:
        raise InputError(f"{path}:{e.lineno}:{e.colno}: invalid JSON: {e.msg}") from None
    if not isinstance(result, dict):
        raise InputError(f"{path}: expected a JSON object")
    need(result, path, "method", "parameters", "outputs")
    return result


def short(name):
    return name.split(".", 1)[1] if "." in name else name


# --------------------------------------------------------------------- local

def plot_local(result, path, outdir):
    need(result, path, "css", "markers", "scaled_sensitivity")
    params = result["parameters"]
    css = np.array([number(result["css"].get(p)) for p in params])
    order = np.argsort(-np.nan_to_num(css, nan=-1.0), kind="stable")
    fig, ax = plt.subplots(figsize=(max(4.0, 1.0 + 0.9 * len(params)), 3.6))
    ax.bar(range(len(params)), css[order], color="C0")
    ax.set_xticks(range(len(params)))
    ax.set_xticklabels([params[i] for i in order], rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("composite scaled sensitivity")
    top = np.nanmax(css) if np.any(np.isfinite(css)) else 1.0
    ax.axhline(1.0, color="0.5", lw=0.8, ls=":")
    ax.axhline(0.01 * top, color="0.5", lw=0.8, ls="--")
    ax.set_title(f"css, sigma: {result.get('sigma_source', '?')}", fontsize=8)
    ax.grid(True, axis="y", lw=0.3)
    save(fig, outdir, "css")

    markers = result["markers"]
    z = np.array([number(v) for v in markers["depth"]])
    fig, axes = plt.subplots(1, 2, figsize=(8.0, 5.2), sharey=True)
    for ax, comp in zip(axes, ("x", "y")):
        for k, p in enumerate(params):
            ss = np.array([number(v) for v in markers[f"ss_{comp}"][p]])
            ax.plot(ss, z, "o-", ms=3, lw=1.2, color=f"C{k % 10}", label=p)
        ax.axvline(0.0, color="0.6", lw=0.6)
        ax.set_xlabel(f"(p / sigma) d{comp}/dp")
        ax.set_title(f"{comp}")
        ax.grid(True, lw=0.3)
    axes[0].set_ylabel("depth z [m] (down)")
    axes[0].invert_yaxis()
    axes[0].legend(fontsize=7, loc="best")
    fig.suptitle("Scaled sensitivities at the markers")
    save(fig, outdir, "local_ss")

    outputs = result["outputs"]
    m = table(result, "scaled_sensitivity", outputs, params)
    fig, ax = plt.subplots(figsize=(max(5.0, 1.2 * len(outputs)), 3.8))
    width = 0.8 / max(len(params), 1)
    for k, p in enumerate(params):
        ax.bar(np.arange(len(outputs)) + (k - (len(params) - 1) / 2) * width, np.nan_to_num(m[:, k]),
               width, color=f"C{k % 10}", label=p)
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xticks(range(len(outputs)))
    ax.set_xticklabels(outputs, rotation=30, ha="right", fontsize=8)
    ax.set_ylabel("(p / |y|) dy/dp")
    ax.legend(fontsize=7)
    ax.grid(True, axis="y", lw=0.3)
    ax.set_title("Scaled sensitivities of the outputs (% per %)")
    save(fig, outdir, "local_outputs")
    return ["css", "local_ss", "local_outputs"]


# ----------------------------------------------------------------------- oat

def plot_oat(result, path, outdir):
    need(result, path, "sweeps", "profiles")
    written = []
    data = result.get("data")
    cmap = plt.get_cmap("viridis")
    for sweep in result["sweeps"]:
        p = sweep["parameter"]
        profiles = [q for q in result["profiles"].get(p, []) if "s" in q]
        if not profiles:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(7.6, 5.4), sharey=True)
        n = len(profiles)
        for k, prof in enumerate(profiles):
            color = cmap(k / max(n - 1, 1) * 0.9)
            z = np.asarray(prof["z"], dtype=float)
            wet = z >= 0.0
            for ax, comp in zip(axes, ("x", "y")):
                v = np.asarray(prof[comp], dtype=float)
                ax.plot(v[wet], z[wet], "-", lw=1.4, color=color, label=f"{prof['value']:.4g}")
        if isinstance(data, dict) and "z" in data:
            for ax, comp in zip(axes, ("x", "y")):
                ax.plot(data[comp], data["z"], "o", ms=3.5, mfc="none", color="k", label="data")
        for ax, comp in zip(axes, ("x", "y")):
            ax.axvline(0.0, color="0.6", lw=0.6)
            ax.xaxis.set_major_locator(MaxNLocator(5))
            ax.set_xlabel(f"{comp} [m]")
            ax.grid(True, lw=0.3)
        axes[0].set_ylabel("depth z [m] (down)")
        axes[0].invert_yaxis()
        axes[1].legend(fontsize=7, title=short(p), title_fontsize=7, loc="best")
        fig.suptitle(f"{result.get('case', '')}: {p} swept")
        stem = f"oat_{p}"
        save(fig, outdir, stem)
        written.append(stem)

    outputs = [o for o in result["outputs"] if o in ("max_abs_x", "max_abs_y", "bottom_z", "misfit")]
    sweeps = result["sweeps"]
    if sweeps and outputs:
        nrows, ncols = len(outputs), len(sweeps)
        fig, axes = plt.subplots(nrows, ncols, figsize=(3.0 * ncols, 2.2 * nrows), squeeze=False)
        for c, sweep in enumerate(sweeps):
            x = np.array([number(v) for v in sweep["values"]])
            for r, o in enumerate(outputs):
                y = np.array([number(v) for v in sweep["outputs"][o]])
                ax = axes[r, c]
                ax.plot(x, y, "o-", ms=3, lw=1.0)
                ax.grid(True, lw=0.3)
                if c == 0:
                    ax.set_ylabel(label(o), fontsize=8)
                if r == nrows - 1:
                    ax.set_xlabel(sweep["parameter"], fontsize=8)
                ax.tick_params(labelsize=7)
        fig.suptitle("Outputs along the sweeps")
        fig.tight_layout()
        save(fig, outdir, "oat_outputs")
        written.append("oat_outputs")
    return written


# -------------------------------------------------------------------- morris

def plot_morris(result, path, outdir):
    need(result, path, "mu_star", "sigma", "mu_star_conf")
    params, outputs = result["parameters"], result["outputs"]
    ms = table(result, "mu_star", outputs, params)
    sd = table(result, "sigma", outputs, params)
    cf = table(result, "mu_star_conf", outputs, params)
    nrows, ncols = panel_grid(len(outputs))
    fig, axes = plt.subplots(nrows, ncols, figsize=(3.8 * ncols, 3.4 * nrows), squeeze=False)
    for i, (ax, o) in enumerate(zip(axes.flat, outputs)):
        reach = ms[i] + np.where(np.isfinite(cf[i]), cf[i], 0.0)
        top = np.nanmax(np.concatenate([reach, sd[i]])) if np.any(np.isfinite(ms[i])) else 1.0
        top = top if top > 0 else 1.0
        line = np.array([0.0, 1.1 * top])
        for ratio, style in ((0.1, ":"), (0.5, "--"), (1.0, "-")):
            ax.plot(line, ratio * line, style, color="0.6", lw=0.7)
        for j, p in enumerate(params):
            if not np.isfinite(ms[i, j]):
                continue
            ax.errorbar(ms[i, j], sd[i, j], xerr=cf[i, j] if np.isfinite(cf[i, j]) else None,
                        fmt="o", ms=5, color=f"C{j % 10}", capsize=2, lw=0.8, label=p)
            ax.annotate(short(p), (ms[i, j], sd[i, j]), textcoords="offset points", xytext=(4, 3), fontsize=7)
        ax.set_xlim(left=0.0, right=1.15 * top)
        ax.set_ylim(bottom=0.0, top=1.15 * top)
        ax.set_xlabel("mu*", fontsize=8)
        ax.set_ylabel("sigma", fontsize=8)
        ax.set_title(label(o), fontsize=9)
        ax.tick_params(labelsize=7)
        ax.grid(True, lw=0.3)
    for ax in list(axes.flat)[len(outputs):]:
        ax.set_visible(False)
    handles, labels_ = axes.flat[0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels_, fontsize=7, loc="lower center", ncol=min(len(params), 5),
                   bbox_to_anchor=(0.5, -0.02))
    fig.suptitle("Morris: mu* against sigma (lines: sigma/mu* = 0.1, 0.5, 1)")
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    save(fig, outdir, "morris")
    return ["morris"]


# --------------------------------------------------------------------- sobol

def plot_sobol(result, path, outdir):
    need(result, path, "S1", "S1_conf", "ST", "ST_conf")
    params, outputs = result["parameters"], result["outputs"]
    s1, c1 = table(result, "S1", outputs, params), table(result, "S1_conf", outputs, params)
    st, ct = table(result, "ST", outputs, params), table(result, "ST_conf", outputs, params)
    nrows, ncols = panel_grid(len(outputs))
    fig, axes = plt.subplots(nrows, ncols, figsize=(max(3.8, 0.9 * len(params) + 1.5) * ncols, 3.4 * nrows),
                             squeeze=False)
    x = np.arange(len(params))
    for i, (ax, o) in enumerate(zip(axes.flat, outputs)):
        def errors(c):
            return np.where(np.isfinite(c[i]), c[i], 0.0)
        ax.bar(x - 0.2, np.nan_to_num(s1[i]), 0.4, yerr=errors(c1), capsize=2, color="C0", label="S1 (first order)")
        ax.bar(x + 0.2, np.nan_to_num(st[i]), 0.4, yerr=errors(ct), capsize=2, color="C1", label="ST (total)")
        if not np.any(np.isfinite(s1[i])):
            ax.text(0.5, 0.5, "constant output:\nindices undefined", ha="center", va="center",
                    transform=ax.transAxes, fontsize=8)
        ax.set_xticks(x)
        ax.set_xticklabels([short(p) for p in params], rotation=30, ha="right", fontsize=7)
        # Small-N estimates leave [0, 1]: show them whole rather than clipped.
        ends = [v for v in np.concatenate([s1[i] + errors(c1), st[i] + errors(ct), s1[i] - errors(c1),
                                           st[i] - errors(ct)]) if np.isfinite(v)]
        ax.set_ylim(min(-0.05, min(ends, default=0.0) - 0.05), max(1.1, max(ends, default=1.0) + 0.05))
        ax.axhspan(1.0, ax.get_ylim()[1], color="0.9", zorder=0)  # above 1: not a share
        ax.axhline(0.0, color="k", lw=0.6)
        ax.set_title(label(o), fontsize=9)
        ax.tick_params(labelsize=7)
        ax.grid(True, axis="y", lw=0.3)
    for ax in list(axes.flat)[len(outputs):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="upper right")
    conf = result.get("confidence", 0.95)
    fig.suptitle(f"Sobol indices with {100 * conf:.0f} % bootstrap intervals (N = {result.get('base_samples', '?')})")
    fig.tight_layout()
    save(fig, outdir, "sobol")
    return ["sobol"]


PLOTTERS = {"local": plot_local, "oat": plot_oat, "morris": plot_morris, "sobol": plot_sobol}


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot a sensitivity result directory.")
    ap.add_argument("result_dir", help="directory with sensitivity.json")
    args = ap.parse_args(argv)
    prog = os.path.basename(sys.argv[0]) or "plot_sensitivity.py"
    try:
        if not os.path.isdir(args.result_dir):
            raise InputError(f"{args.result_dir}: not a directory")
        path = os.path.join(args.result_dir, "sensitivity.json")
        result = read_result(path)
        method = result["method"]
        if method not in PLOTTERS:
            raise InputError(f"{path}: method: expected one of {', '.join(PLOTTERS)}, got {method!r}")
        outdir = os.path.join(args.result_dir, "plots")
        os.makedirs(outdir, exist_ok=True)
        written = PLOTTERS[method](result, path, outdir)
    except (InputError, KeyError, TypeError) as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    print(f"{prog}: wrote {os.path.join(args.result_dir, 'plots')}/{{{','.join(written)}}}.{{png,svg}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
