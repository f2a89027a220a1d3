"""The paper's figures from a run folder (matplotlib, Agg backend; no display needed).

fig4_xy.png         XY plane with adaptive pulling (a) and without (b): X_B_targets, X_B,
                    X̂_EE_des, X_H and the swept footprint; |p_y| over time (c)     (Fig. 4)
fig5_time.png       p_sat (x, y) (a); k_ŷ and α_B (b) over time, the adaptive trial  (Fig. 5)
fig6_deviation.png  boxplots of mean |p_y| with the sign test (a); |p_y| over normalised
                    time across subjects (b)                                       (Fig. 6)
drift_sweep.png     how the figures move with the walker's drift scale
fig7_poc.png        the proof of concept with the costmap                          (Fig. 7 left)
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.evaluation.deviation import lateral_deviation, normalized_py_profile
from adaptive_guide.evaluation.footprint import swept_footprint_mask
from adaptive_guide.evaluation.polygons import rectangle
from adaptive_guide.evaluation.trace import RunTrace, trace_from_arrays

COLORS = {
    "targets": "#b8860b",  # dark yellow (the paper's X_B_targets)
    "base": "black",
    "ee": "red",
    "human": "#7b2d8e",  # purple
    "adaptive": "#1f77b4",
    "baseline": "#d62728",
}


def load_trace(run_dir: Path, report: dict) -> RunTrace:
    with np.load(Path(run_dir) / report["trial_dir"] / "trace.npz") as data:
        return trace_from_arrays(data)


def abs_py(trace: RunTrace) -> tuple[np.ndarray, np.ndarray]:
    """(t [s], |p_y| [m]) from the ground-truth Σ_H and Σ_H_des."""
    t, v = [], []
    for ti, h, d in zip(trace.t_s, trace.human, trace.human_desired, strict=True):
        if h is not None and d is not None:
            t.append(ti)
            v.append(abs(lateral_deviation(h, d)))
    return np.asarray(t), np.asarray(v)


def draw_footprint(ax, trace: RunTrace, grid_m: float = 0.02) -> None:
    base = np.asarray(trace.base, float)
    mask, lo, g = swept_footprint_mask(base, rd.BASE_LENGTH_M, rd.BASE_WIDTH_M, grid_m)
    extent = (lo[0] - g / 2, lo[0] + (mask.shape[1] - 0.5) * g, lo[1] - g / 2,
              lo[1] + (mask.shape[0] - 0.5) * g)  # fmt: skip
    ax.imshow(
        np.where(mask, 1.0, np.nan), origin="lower", extent=extent, cmap="Greys", vmin=0,
        vmax=2.5, alpha=0.6, interpolation="nearest", zorder=0,
    )  # fmt: skip


def draw_xy(ax, trace: RunTrace, title: str, legend: bool = True) -> None:
    draw_footprint(ax, trace)
    tg = np.asarray(trace.targets, float).reshape(-1, 2)
    if len(tg):
        ax.plot(tg[::3, 0], tg[::3, 1], ".", color=COLORS["targets"], ms=3, label="$X_{B,targets}$")
    b = np.asarray(trace.base, float)
    ax.plot(b[:, 0], b[:, 1], "-", color=COLORS["base"], lw=1.2, label="$X_B$")
    ee = np.array([e for e in trace.ee_desired if e is not None], float).reshape(-1, 2)
    ax.plot(ee[:, 0], ee[:, 1], "--", color=COLORS["ee"], lw=1.0, label=r"$\hat{X}_{EE,des}$")
    h = np.array([x for x in trace.human if x is not None], float).reshape(-1, 2)
    ax.plot(h[:, 0], h[:, 1], "-", color=COLORS["human"], lw=1.0, label="$X_H$")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    if legend:
        ax.plot([], [], "s", color="0.75", label="swept footprint")
        ax.legend(fontsize=7, loc="best")


def fig4_xy(run_dir: Path, adaptive: dict, baseline: dict, path: Path) -> Path:
    ta, tb = load_trace(run_dir, adaptive), load_trace(run_dir, baseline)
    fig = plt.figure(figsize=(7.5, 9.0))
    gs = fig.add_gridspec(3, 1, height_ratios=[1.0, 1.0, 0.55])
    for i, (tr, rep, lab) in enumerate(((ta, adaptive, "a"), (tb, baseline, "b"))):
        ax = fig.add_subplot(gs[i])
        draw_xy(
            ax, tr,
            f"({lab}) subject {rep['subject']}, {rep['condition']}: outside footprint "
            f"{rep['outside_footprint_walking_pct']:.2f} % (walking), "
            f"{rep['outside_footprint_pct']:.2f} % (all)",
            legend=i == 0,
        )  # fmt: skip
    ax = fig.add_subplot(gs[2])
    for tr, rep in ((ta, adaptive), (tb, baseline)):
        t, v = abs_py(tr)
        ax.plot(t, v, color=COLORS[rep["condition"]], lw=1.0, label=rep["condition"])
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$|p_y|$ [m]")
    ax.set_title("(c) lateral deviation of $\\Sigma_H$ from $\\Sigma_{H,des}$", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def fig5_time(run_dir: Path, adaptive: dict, path: Path) -> Path:
    tr = load_trace(run_dir, adaptive)
    t = np.asarray(tr.t_s)
    ps = np.array([[np.nan, np.nan] if p is None else p for p in tr.p_sat], float).reshape(-1, 2)
    ky = np.array([np.nan if k is None else k for k in tr.k_y_n_per_m], float)
    al = np.array([np.nan if a is None else a for a in tr.alpha_base], float)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(7.0, 5.0), sharex=True)
    a1.plot(t, ps[:, 0], label="$p^{sat}_x$")
    a1.plot(t, ps[:, 1], label="$p^{sat}_y$")
    a1.set_ylabel("$p^{sat}$ [m]")
    a1.legend(fontsize=8)
    a1.grid(alpha=0.3)
    a1.set_title(f"(a) pulling vector, subject {adaptive['subject']}, adaptive", fontsize=9)
    a2.plot(t, ky, color="tab:green", label="$k_{\\hat{y}}$")
    a2.set_ylabel("$k_{\\hat{y}}$ [N/m]")
    a2.grid(alpha=0.3)
    a3 = a2.twinx()
    a3.plot(t, al, color="tab:orange", label="$\\alpha_B$")
    a3.set_ylabel("$\\alpha_B$")
    a3.set_ylim(-0.05, 1.05)
    a2.set_xlabel("t [s]")
    a2.set_title("(b) lateral stiffness and base torque gain", fontsize=9)
    h1, l1 = a2.get_legend_handles_labels()
    h2, l2 = a3.get_legend_handles_labels()
    a2.legend(h1 + h2, l1 + l2, fontsize=8, loc="upper left")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def stars(p: float | None) -> str:
    if p is None:
        return "n/a"
    return "***" if p < 0.001 else "**" if p < 0.01 else "*" if p < 0.05 else "n.s."


def fig6_deviation(run_dir: Path, reports: Sequence[dict], p: float | None, path: Path) -> Path:
    conds = [c for c in ("adaptive", "baseline") if any(r["condition"] == c for r in reports)]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9.0, 3.8), gridspec_kw={"width_ratios": [1, 2]})
    data = [[r["mean_abs_py_m"] for r in reports if r["condition"] == c] for c in conds]
    a1.boxplot(data, tick_labels=conds, widths=0.5)
    for i, d in enumerate(data):
        a1.plot(np.full(len(d), i + 1.0), d, ".", color=COLORS[conds[i]], alpha=0.7)
    if len(conds) == 2:
        top = max(max(d) for d in data if d) * 1.08
        a1.plot([1, 1, 2, 2], [top * 0.97, top, top, top * 0.97], "k-", lw=0.8)
        label = stars(p) + ("" if p is None else f"\np = {p:.2g}")
        a1.text(1.5, top, label, ha="center", va="bottom", fontsize=8)
        a1.set_ylim(top=top * 1.25)
    a1.set_ylabel("mean $|p_y|$ [m]")
    a1.set_title("(a) sign test", fontsize=9)
    a1.grid(alpha=0.3)
    bins = 50
    x = (np.arange(bins) + 0.5) / bins
    for c in conds:
        prof = np.array(
            [normalized_py_profile(load_trace(run_dir, r), bins) for r in reports
             if r["condition"] == c], dtype=float,
        )  # fmt: skip
        m = np.nanmean(prof, axis=0)
        lo, hi = np.nanpercentile(prof, 25, axis=0), np.nanpercentile(prof, 75, axis=0)
        a2.plot(x, m, color=COLORS[c], label=f"{c} (mean, IQR)")
        a2.fill_between(x, lo, hi, color=COLORS[c], alpha=0.2)
    a2.axhline(rd.BASE_WIDTH_M / 2, color="0.4", ls=":", lw=0.8, label="half base width")
    a2.set_xlabel("normalised time")
    a2.set_ylabel("$|p_y|$ [m]")
    a2.set_title("(b) over the trials, all subjects", fontsize=9)
    a2.legend(fontsize=8)
    a2.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def drift_sweep_plot(rows: Sequence[dict], path: Path) -> Path:
    s = np.array([r["drift_scale"] for r in rows], float)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.5, 3.4))
    for c in ("adaptive", "baseline"):
        a1.plot(s, [r[f"{c}_outside_footprint_walking_pct"] for r in rows], "o-",
                color=COLORS[c], label=c)  # fmt: skip
        a2.plot(s, [r[f"{c}_mean_abs_py_m"] for r in rows], "o-", color=COLORS[c], label=c)
    a1.axhline(22.84, color=COLORS["baseline"], ls=":", lw=0.8, label="paper baseline 22.84 %")
    a1.set_xlabel("walker drift scale")
    a1.set_ylabel("outside footprint [% of time, walking]")
    a2.set_xlabel("walker drift scale")
    a2.set_ylabel("mean $|p_y|$ [m]")
    for a in (a1, a2):
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def fig7_poc(
    traces: Sequence[tuple[dict, RunTrace]],
    costmap: tuple[np.ndarray, tuple[float, float], float] | None,
    scenario,
    path: Path,
    highlight: int = 0,
) -> Path:
    """XY of the proof of concept over the costmap (cost grid, origin xy, resolution)."""
    fig, ax = plt.subplots(figsize=(8.0, 5.5))
    if costmap is not None:
        grid, (ox, oy), res = costmap
        ny, nx = grid.shape
        ax.imshow(
            np.ma.masked_less_equal(grid.astype(float), 0), origin="lower", cmap="Greys",
            extent=(ox, ox + nx * res, oy, oy + ny * res), vmin=0, vmax=255, alpha=0.8, zorder=0,
        )  # fmt: skip
    for w in scenario.walls:
        ax.plot([w.x0_m, w.x1_m], [w.y0_m, w.y1_m], "-", color="0.2", lw=2)
    for b in scenario.boxes:
        r = rectangle(b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m)
        ax.fill(r[:, 0], r[:, 1], color="#8c564b", alpha=0.7)
    for ped in scenario.pedestrians:
        wp = np.asarray(ped.waypoints_m, float)
        ax.plot(wp[:, 0], wp[:, 1], "g--", lw=1, label="pedestrian path")
    for i, (_rep, tr) in enumerate(traces):
        b = np.asarray(tr.base, float)
        h = np.array([x for x in tr.human if x is not None], float).reshape(-1, 2)
        if i == highlight:
            draw_footprint(ax, tr)
            tg = np.asarray(tr.targets, float).reshape(-1, 2)
            if len(tg):
                ax.plot(tg[:, 0], tg[:, 1], ".", color=COLORS["targets"], ms=3,
                        label="$X_{B,targets}$ (all sent)")  # fmt: skip
            ee = np.array([e for e in tr.ee_desired if e is not None], float).reshape(-1, 2)
            ax.plot(b[:, 0], b[:, 1], "-", color="black", lw=1.3, label="$X_B$")
            ax.plot(ee[:, 0], ee[:, 1], "--", color="red", lw=1, label=r"$\hat{X}_{EE,des}$")
            ax.plot(h[:, 0], h[:, 1], "-", color=COLORS["human"], lw=1.2, label="$X_H$")
        else:
            ax.plot(b[:, 0], b[:, 1], "-", color="black", lw=0.4, alpha=0.4)
            ax.plot(h[:, 0], h[:, 1], "-", color=COLORS["human"], lw=0.4, alpha=0.4)
    n = len(traces)
    col = sum(int(r["collisions"]) for r, _ in traces)
    ax.set_title(f"proof of concept: {n} subjects, {col} collisions (base, arm, person)",
                 fontsize=9)  # fmt: skip
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.legend(fontsize=7, loc="lower right")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
