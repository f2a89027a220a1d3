"""A sweep's report folder: the trials as CSV, the sensitivity of four figures to each swept
parameter (plots and numbers) and heatmaps for each pair of parameters.

- ``trials.csv``: one line per stored trial of this sweep (identity, parameters, figures);
- ``sensitivity.json``: per parameter, condition and figure, the mean, smallest and largest
  value at each level (across its trials: subjects x seeds) and the Spearman rank correlation
  of the figure with the parameter (across trials);
- ``sens_<param>.png``: outside-footprint % (walking), mean |p_y|, peak hand force and time
  to goal against the parameter, one colour per condition (each trial a dot, the mean per
  value a line);
- ``heat_<a>__<b>.png``: for a pair, the mean of each figure per cell, one row per condition.

A parameter with more than ``MAX_LEVELS`` distinct numeric values (a random design) is put
into ``BINS`` equal-width bins for the lines and heatmaps.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections.abc import Sequence
from itertools import combinations
from pathlib import Path

import numpy as np

#: (store column, axis label) of the figures plotted
PLOTTED = (
    ("outside_footprint_walking_pct", "outside footprint (walking) [%]"),
    ("mean_abs_py_m", "mean |p_y| [m]"),
    ("max_hand_force_n", "peak hand force [N]"),
    ("time_to_goal_s", "time to goal [s]"),
)
MAX_LEVELS = 12
BINS = 6
COLOURS = {"adaptive": "tab:blue", "baseline": "tab:orange"}


def _num(v) -> float:
    return float(v) if isinstance(v, int | float) and not isinstance(v, bool) else math.nan


def levels(values: Sequence) -> tuple[list, list[str], np.ndarray]:
    """(level of each value, the level labels in order, numeric level positions)."""
    nums = [_num(v) for v in values]
    numeric = all(math.isfinite(x) for x in nums)
    uniq = sorted(set(nums)) if numeric else sorted({str(v) for v in values})
    if numeric and len(uniq) > MAX_LEVELS:
        lo, hi = min(nums), max(nums)
        edges = np.linspace(lo, hi, BINS + 1)
        idx = np.clip(np.searchsorted(edges, nums, side="right") - 1, 0, BINS - 1)
        centres = 0.5 * (edges[:-1] + edges[1:])
        return [int(i) for i in idx], [f"{c:.3g}" for c in centres], centres
    if numeric:
        pos = {u: i for i, u in enumerate(uniq)}
        return [pos[x] for x in nums], [f"{u:g}" for u in uniq], np.asarray(uniq, float)
    pos = {u: i for i, u in enumerate(uniq)}
    return [pos[str(v)] for v in values], list(uniq), np.arange(len(uniq), dtype=float)


def rows_varying(rows: Sequence[dict], param: str, nominal: dict | None = None) -> list[dict]:
    """The rows that show ``param``'s effect: those with it, and, in a one-at-a-time design
    (``nominal``: dotted key -> nominal value), every other parameter at its nominal."""
    col = f"param.{param}"
    others = {k: v for k, v in (nominal or {}).items() if k != param}
    return [r for r in rows if col in r and all(r.get(f"param.{k}") == v
                                                for k, v in others.items())]  # fmt: skip


def sensitivity(rows: Sequence[dict], params: Sequence[str], nominal: dict | None = None) -> dict:
    """Per parameter, condition and figure: the level labels, the mean, min and max per level
    (across the level's trials) and the Spearman rank correlation with the parameter (None
    where it is undefined). ``nominal``: a one-at-a-time design's nominal point
    (:func:`rows_varying`)."""
    from scipy.stats import spearmanr

    out: dict = {}
    for p in params:
        col = f"param.{p}"
        rs = rows_varying(rows, p, nominal)
        lv, labels, _ = levels([r[col] for r in rs])
        numeric = all(math.isfinite(_num(r[col])) for r in rs)
        entry: dict = {"levels": labels}
        for cond in sorted({r["condition"] for r in rs}):
            per: dict = {}
            for fig, _ in PLOTTED:
                means, lows, highs = [], [], []
                for i in range(len(labels)):
                    v = [_num(r.get(fig)) for r, lev in zip(rs, lv, strict=True)
                         if lev == i and r["condition"] == cond]  # fmt: skip
                    v = [x for x in v if math.isfinite(x)]
                    means.append(float(np.mean(v)) if v else None)
                    # the spread across the level's trials (subjects x seeds)
                    lows.append(float(min(v)) if v else None)
                    highs.append(float(max(v)) if v else None)
                xy = [(_num(r[col]), _num(r.get(fig))) for r in rs if r["condition"] == cond]
                xy = [(x, y) for x, y in xy if math.isfinite(x) and math.isfinite(y)]
                rho = None
                if numeric and len(xy) >= 3 and len({x for x, _ in xy}) > 1 and \
                        len({y for _, y in xy}) > 1:  # fmt: skip
                    rho = float(spearmanr(*zip(*xy, strict=True)).statistic)
                per[fig] = {"mean_per_level": means, "min_per_level": lows,
                            "max_per_level": highs, "spearman_rho": rho}  # fmt: skip
            entry[cond] = per
        out[p] = entry
    return out


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)


def sensitivity_plot(
    rows: Sequence[dict], param: str, path: Path, nominal: dict | None = None
) -> None:
    """The four figures against ``param``: dots per trial, the mean per level as a line."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    col = f"param.{param}"
    rs = rows_varying(rows, param, nominal)
    lv, labels, pos = levels([r[col] for r in rs])
    fig, axes = plt.subplots(1, len(PLOTTED), figsize=(4.0 * len(PLOTTED), 3.4))
    for ax, (key, label) in zip(axes, PLOTTED, strict=True):
        for cond in sorted({r["condition"] for r in rs}):
            c = COLOURS.get(cond)
            pts = [(pos[lev], _num(r.get(key))) for r, lev in zip(rs, lv, strict=True)
                   if r["condition"] == cond]  # fmt: skip
            xs = [x for x, y in pts if math.isfinite(y)]
            ys = [y for x, y in pts if math.isfinite(y)]
            ax.scatter(xs, ys, s=12, alpha=0.5, color=c)
            means = [(p, np.mean([y for x, y in pts if x == p and math.isfinite(y)]))
                     for p in pos if any(x == p and math.isfinite(y) for x, y in pts)]  # fmt: skip
            if means:
                ax.plot(*zip(*means, strict=True), "-o", color=c, label=cond, ms=4)
        ax.set_xlabel(param)
        ax.set_ylabel(label)
        if not all(math.isfinite(_num(r[col])) for r in rs) or len(labels) <= MAX_LEVELS:
            ax.set_xticks(pos, labels, rotation=30, fontsize=7)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def heatmap(rows: Sequence[dict], a: str, b: str, path: Path) -> None:
    """The mean of each figure per (a, b) cell; one row of panels per condition."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rs = [r for r in rows if f"param.{a}" in r and f"param.{b}" in r]
    la, lab_a, _ = levels([r[f"param.{a}"] for r in rs])
    lb, lab_b, _ = levels([r[f"param.{b}"] for r in rs])
    conds = sorted({r["condition"] for r in rs})
    fig, axes = plt.subplots(len(conds), len(PLOTTED), squeeze=False,
                             figsize=(3.6 * len(PLOTTED), 3.0 * len(conds)))  # fmt: skip
    for i, cond in enumerate(conds):
        for j, (key, label) in enumerate(PLOTTED):
            grid = np.full((len(lab_b), len(lab_a)), np.nan)
            for ia in range(len(lab_a)):
                for ib in range(len(lab_b)):
                    v = [_num(r.get(key)) for r, x, y in zip(rs, la, lb, strict=True)
                         if x == ia and y == ib and r["condition"] == cond]  # fmt: skip
                    v = [x for x in v if math.isfinite(x)]
                    if v:
                        grid[ib, ia] = np.mean(v)
            ax = axes[i, j]
            im = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
            for (ib, ia), v in np.ndenumerate(grid):  # the number in each cell
                if np.isfinite(v):
                    ax.text(ia, ib, f"{v:.3g}", ha="center", va="center", fontsize=7, color="w")
            ax.set_xticks(range(len(lab_a)), lab_a, rotation=30, fontsize=7)
            ax.set_yticks(range(len(lab_b)), lab_b, fontsize=7)
            ax.set_xlabel(a, fontsize=8)
            ax.set_ylabel(b, fontsize=8)
            ax.set_title(f"{cond}: {label}", fontsize=8)
            fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def write_trials_csv(rows: Sequence[dict], params: Sequence[str], path: Path) -> None:
    from adaptive_guide.experiments.sweep import FIGURES

    cols = ["key", "point_index", "scenario", "subject", "sweep_seed", "seed", "condition",
            *(f"param.{p}" for p in params), *FIGURES, "worker"]  # fmt: skip
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: r.get(k) for k in cols})


def write_sweep_report(
    rows: Sequence[dict], params: Sequence[str], out_dir: Path, nominal: dict | None = None
) -> dict:
    """The report folder ``out_dir`` for ``rows`` (this sweep's trials) over ``params``.
    ``nominal``: a one-at-a-time design's nominal point (each parameter's figures from the
    points where only it moves; no heatmaps: no pair moves together)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    write_trials_csv(rows, params, out_dir / "trials.csv")
    sens = sensitivity(rows, params, nominal) if rows else {}
    (out_dir / "sensitivity.json").write_text(json.dumps(sens, indent=2) + "\n")
    if rows:
        for p in params:
            sensitivity_plot(rows, p, out_dir / f"sens_{_safe(p)}.png", nominal)
        for a, b in combinations(params, 2) if nominal is None else ():
            heatmap(rows, a, b, out_dir / f"heat_{_safe(a)}__{_safe(b)}.png")
    return sens
