#!/usr/bin/python3
"""Plots of a fit result directory, the way the thesis draws them.

    plot_fit.py RESULT_DIR

Reads RESULT_DIR/profiles.csv (columns case, z, x_measured, y_measured,
x_model, y_model, optional sigma_x, sigma_y; lines starting with '#' are
comments) and RESULT_DIR/result.json ("parameters": [{"name", "case", ...}],
"correlation": matrix in the order of "parameters", null for undefined
entries).  Writes RESULT_DIR/plots/

    profiles.{png,svg}     one panel per case: x and y against depth z (z
                           points down, so depth increases downward); markers
                           = measured (horizontal error bars +-sigma when
                           given), lines = model; with the optional columns
                           x_discrepancy, y_discrepancy, x_discrepancy_sd,
                           y_discrepancy_sd (a fit with a discrepancy) also
                           the model plus the discrepancy, dashed, with its
                           95 % band
    residuals.{png,svg}    measured - model against depth per case, divided by
                           sigma when every marker has one (dimensionless),
                           otherwise in metres
    correlation.{png,svg}  the correlation matrix with the values written in;
                           undefined entries (non-identifiable parameters)
                           grey with "n/a"

Exit status 0 on success, 2 with a message naming the file (and line and
column) on missing or malformed input.  Needs Debian's python3-matplotlib;
uses the Agg backend (no display).
"""

import argparse
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
matplotlib.rcParams["svg.fonttype"] = "none"  # text stays text: smaller files, searchable labels
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

REQUIRED = ["case", "z", "x_measured", "y_measured", "x_model", "y_model"]
OPTIONAL = ["sigma_x", "sigma_y"]
# With [discrepancy] model = "gp": the estimated discrepancy and its sd.
DISCREPANCY = ["x_discrepancy", "y_discrepancy", "x_discrepancy_sd", "y_discrepancy_sd"]


class InputError(Exception):
    pass


def read_profiles(path):
    """Return {case: {column: np.array}} in the order the cases appear."""
    if not os.path.isfile(path):
        raise InputError(f"{path}: file not found")
    with open(path, newline="") as f:
        lines = [(i + 1, line) for i, line in enumerate(f) if line.strip() and not line.lstrip().startswith("#")]
    if not lines:
        raise InputError(f"{path}: no header line")
    header_lineno = lines[0][0]
    rows = list(csv.reader([line for _, line in lines]))
    header = [h.strip() for h in rows[0]]
    seen = set()
    for h in header:
        if h in seen:
            raise InputError(f"{path}:{header_lineno}: duplicate column '{h}'")
        seen.add(h)
    missing = [c for c in REQUIRED if c not in header]
    if missing:
        raise InputError(f"{path}:{header_lineno}: missing column(s) {', '.join(missing)} "
                         f"(need {', '.join(REQUIRED)})")
    if len(rows) < 2:
        raise InputError(f"{path}: no data rows")
    col = {h: k for k, h in enumerate(header)}
    numeric = [c for c in REQUIRED[1:] + OPTIONAL + DISCREPANCY if c in col]
    cases = {}
    for (lineno, _), row in zip(lines[1:], rows[1:]):
        if len(row) != len(header):
            raise InputError(f"{path}:{lineno}: {len(row)} fields, header has {len(header)}")
        case = row[col["case"]].strip()
        d = cases.setdefault(case, {c: [] for c in numeric})
        for c in numeric:
            text = row[col[c]].strip()
            if c in OPTIONAL and text.lower() in ("", "nan"):
                d[c].append(math.nan)  # sigma not given (a fit with sigma estimated writes nan)
                continue
            try:
                v = float(text)
            except ValueError:
                raise InputError(f"{path}:{lineno}: column '{c}': expected a number, got '{text}'") from None
            if not math.isfinite(v):
                raise InputError(f"{path}:{lineno}: column '{c}': {text} is not finite")
            if c in OPTIONAL and v <= 0.0:
                raise InputError(f"{path}:{lineno}: column '{c}': sigma must be > 0, got {text}")
            d[c].append(v)
    out = {}
    for case, d in cases.items():
        arr = {c: np.asarray(v, dtype=float) for c, v in d.items()}
        order = np.argsort(arr["z"], kind="stable")
        out[case] = {c: v[order] for c, v in arr.items()}
    return out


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
    params = result.get("parameters")
    if not isinstance(params, list):
        raise InputError(f"{path}: missing 'parameters' array")
    labels = []
    for k, p in enumerate(params):
        if not isinstance(p, dict) or "name" not in p:
            raise InputError(f"{path}: parameters[{k}] has no 'name'")
        case = p.get("case")
        name = str(p["name"]) + (f" [{case}]" if case not in (None, "") else "")
        # The correlations are of the fitted coordinates: log p for a log transform.
        labels.append(f"log({name})" if p.get("transform") == "log" else name)
    corr = result.get("correlation")
    if corr is None and isinstance(result.get("identifiability"), dict):
        corr = result["identifiability"].get("correlation")
    if corr is None:
        raise InputError(f"{path}: missing 'correlation' matrix")
    if not isinstance(corr, list) or len(corr) != len(labels) or any(
            not isinstance(r, list) or len(r) != len(labels) for r in corr):
        raise InputError(f"{path}: 'correlation' must be a {len(labels)} x {len(labels)} matrix "
                         f"(one row and column per entry of 'parameters')")
    m = np.full((len(labels), len(labels)), np.nan)
    for i, r in enumerate(corr):
        for j, v in enumerate(r):
            if v is None:
                continue
            if not isinstance(v, (int, float)) or isinstance(v, bool):
                raise InputError(f"{path}: correlation[{i}][{j}]: expected a number or null, got {v!r}")
            m[i, j] = float(v)
    return labels, m


def panel_grid(n):
    ncols = min(n, 4)
    nrows = int(math.ceil(n / ncols))
    return nrows, ncols


def save(fig, outdir, stem):
    for ext in ("png", "svg"):
        fig.savefig(os.path.join(outdir, f"{stem}.{ext}"), dpi=150, bbox_inches="tight")
    plt.close(fig)


def sigma_of(d, key):
    s = d.get(key)
    if s is None or not np.all(np.isfinite(s)):
        return None
    return s


def plot_profiles(cases, outdir):
    nrows, ncols = panel_grid(len(cases))
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.0 * ncols, 5.4 * nrows), squeeze=False, sharey=True)
    for ax, (case, d) in zip(axes.flat, cases.items()):
        z = d["z"]
        for comp, color, marker in (("x", "C0", "o"), ("y", "C1", "s")):
            s = d.get(f"sigma_{comp}")
            has_sigma = s is not None and np.any(np.isfinite(s))
            ax.errorbar(d[f"{comp}_measured"], z, xerr=np.where(np.isfinite(s), s, 0.0) if has_sigma else None,
                        fmt=marker, ms=4, mfc="none", color=color, capsize=2, lw=0.8,
                        label=f"{comp} measured")
            ax.plot(d[f"{comp}_model"], z, "-", color=color, lw=1.5, label=f"{comp} model")
            if f"{comp}_discrepancy" in d:
                # The model plus the estimated discrepancy, with its 95 % band.
                total, sd = d[f"{comp}_model"] + d[f"{comp}_discrepancy"], d[f"{comp}_discrepancy_sd"]
                ax.plot(total, z, "--", color=color, lw=1.0, label=f"{comp} model + discrepancy")
                ax.fill_betweenx(z, total - 1.96 * sd, total + 1.96 * sd, color=color, alpha=0.15, lw=0)
        ax.axvline(0.0, color="0.6", lw=0.6)
        if z.min() <= 0.0 <= z.max() or z.min() < 0.0:
            ax.axhline(0.0, color="tab:blue", lw=0.6, ls="--")  # waterline
        ax.set_title(f"{case}", fontsize=9)
        ax.set_xlabel("x, y [m]")
        ax.grid(True, lw=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("depth z [m] (down)")
    axes.flat[0].invert_yaxis()  # shared: z increases downward in every panel
    for ax in list(axes.flat)[len(cases):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="best")
    fig.suptitle("Measured markers and model profile")
    save(fig, outdir, "profiles")


def plot_residuals(cases, outdir):
    weighted = all(sigma_of(d, "sigma_x") is not None and sigma_of(d, "sigma_y") is not None for d in cases.values())
    nrows, ncols = panel_grid(len(cases))
    fig, axes = plt.subplots(nrows, ncols, figsize=(4.0 * ncols, 5.4 * nrows), squeeze=False, sharey=True)
    for ax, (case, d) in zip(axes.flat, cases.items()):
        z = d["z"]
        for comp, color, marker in (("x", "C0", "o"), ("y", "C1", "s")):
            r = d[f"{comp}_measured"] - d[f"{comp}_model"]
            if weighted:
                r = r / d[f"sigma_{comp}"]
            ax.plot(r, z, marker + "-", ms=4, mfc="none", lw=0.6, color=color, label=f"{comp}")
        ax.axvline(0.0, color="k", lw=0.8)
        if weighted:
            for v in (-2.0, 2.0):
                ax.axvline(v, color="0.6", lw=0.6, ls=":")
        rms = math.sqrt(np.mean(np.concatenate([
            ((d["x_measured"] - d["x_model"]) / (d["sigma_x"] if weighted else 1.0)) ** 2,
            ((d["y_measured"] - d["y_model"]) / (d["sigma_y"] if weighted else 1.0)) ** 2])))
        # Two lines: long case names side by side overlapped on one.
        ax.set_title(f"{case}\nrms {rms:.3g}{'' if weighted else ' m'}", fontsize=9)
        ax.set_xlabel("(measured - model) / sigma" if weighted else "measured - model [m]")
        ax.grid(True, lw=0.3)
    for ax in axes[:, 0]:
        ax.set_ylabel("depth z [m] (down)")
    axes.flat[0].invert_yaxis()
    for ax in list(axes.flat)[len(cases):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7, loc="best")
    fig.suptitle("Weighted residuals" if weighted else "Residuals (no sigma: raw)")
    save(fig, outdir, "residuals")


def plot_correlation(labels, m, outdir):
    p = len(labels)
    size = max(4.0, 0.7 * p + 2.5)
    fig, ax = plt.subplots(figsize=(size + 1.0, size))
    cmap = plt.get_cmap("RdBu_r").copy()
    cmap.set_bad("0.8")
    im = ax.imshow(np.ma.masked_invalid(m), cmap=cmap, vmin=-1.0, vmax=1.0)
    fontsize = 9 if p <= 8 else (7 if p <= 14 else 5)
    for i in range(p):
        for j in range(p):
            v = m[i, j]
            text = "n/a" if not np.isfinite(v) else f"{v:.2f}"
            color = "white" if np.isfinite(v) and abs(v) > 0.6 else "black"
            ax.text(j, i, text, ha="center", va="center", fontsize=fontsize, color=color)
    ax.set_xticks(range(p))
    ax.set_yticks(range(p))
    ax.set_xticklabels(labels, rotation=45, ha="right", fontsize=8)
    ax.set_yticklabels(labels, fontsize=8)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04, label="correlation")
    ax.set_title("Parameter correlation")
    save(fig, outdir, "correlation")


def main(argv=None):
    ap = argparse.ArgumentParser(description="Plot a fit result directory (profiles, residuals, correlation).")
    ap.add_argument("result_dir", help="directory with profiles.csv and result.json")
    args = ap.parse_args(argv)
    prog = os.path.basename(sys.argv[0]) or "plot_fit.py"
    try:
        if not os.path.isdir(args.result_dir):
            raise InputError(f"{args.result_dir}: not a directory")
        cases = read_profiles(os.path.join(args.result_dir, "profiles.csv"))
        labels, corr = read_result(os.path.join(args.result_dir, "result.json"))
        outdir = os.path.join(args.result_dir, "plots")
        os.makedirs(outdir, exist_ok=True)
        plot_profiles(cases, outdir)
        plot_residuals(cases, outdir)
        if labels:
            plot_correlation(labels, corr, outdir)
        else:
            print(f"{prog}: no parameters in result.json: correlation plot skipped", file=sys.stderr)
    except InputError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    except OSError as e:
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 2
    print(f"{prog}: wrote {os.path.join(args.result_dir, 'plots')}/{{profiles,residuals,correlation}}.{{png,svg}}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
