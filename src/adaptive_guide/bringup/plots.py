"""Paper-style plots of one run (matplotlib, Agg backend), ROS-free.

- :func:`plot_xy` — the XY plane as in Fig. 4 and Fig. 7 (left): the obstacles (and the map when
  one was published), the base's swept footprint (grey), X_B_targets (dark yellow points), X_B
  (black), X̂_EE_des (dashed red) and X_H (purple, ground truth Σ_H), start and goal.
- :func:`plot_timeseries` — Fig. 5: (a) p_sat x and y, (b) k_ŷ and α_B over time; plus |p_y|
  (Fig. 4c) in a third panel.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Polygon

from adaptive_guide import robot_description as rd
from adaptive_guide.emulator.scenario import Scenario
from adaptive_guide.evaluation.deviation import abs_py_series
from adaptive_guide.evaluation.footprint import swept_footprint_mask
from adaptive_guide.evaluation.polygons import rectangle
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.geometry import yaw_from_quat

DARK_YELLOW = "#c8a000"
PURPLE = "#7b2f9e"


def _xy(seq) -> np.ndarray:
    pts = [(p[0], p[1]) for p in seq if p is not None]
    return np.asarray(pts, dtype=float).reshape(-1, 2)


def _draw_map(ax, map_msg: Any) -> None:
    """Occupied cells of a nav_msgs/OccupancyGrid-like object (duck-typed, no rospy)."""
    info = map_msg.info
    w, h, res = int(info.width), int(info.height), float(info.resolution)
    if w * h == 0 or len(map_msg.data) != w * h:
        return
    grid = np.asarray(map_msg.data, dtype=np.int16).reshape(h, w)
    img = np.where(grid > 50, 1.0, np.where(grid < 0, 0.3, 0.0))
    o = info.origin.position
    q = info.origin.orientation
    yaw = yaw_from_quat((q.x, q.y, q.z, q.w))
    if abs(yaw) > 1e-3:
        return  # rotated maps are not drawn (the scenario's obstacles still are)
    ax.imshow(
        img,
        origin="lower",
        extent=(o.x, o.x + w * res, o.y, o.y + h * res),
        cmap="Greys",
        vmin=0.0,
        vmax=1.5,
        alpha=0.6,
        zorder=0,
    )


def plot_xy(
    trace: RunTrace,
    scenario: Scenario,
    path: Path,
    extras: dict | None = None,
    map_msg: Any = None,
    title: str | None = None,
) -> Path:
    """XY trajectories (Fig. 4 / Fig. 7 left) into ``path`` (PNG)."""
    extras = extras or {}
    fig, ax = plt.subplots(figsize=(8.0, 6.5), dpi=110)
    if map_msg is not None:
        _draw_map(ax, map_msg)
    for w in scenario.walls:
        ax.plot([w.x0_m, w.x1_m], [w.y0_m, w.y1_m], color="0.25", lw=2.5, zorder=1)
    for b in scenario.boxes:
        corners = rectangle(b.x_m, b.y_m, b.yaw_rad, b.size_x_m, b.size_y_m)
        ax.add_patch(Polygon(corners, closed=True, fc="0.55", ec="0.2", zorder=1))
    for ped in scenario.pedestrians:
        wp = np.asarray(ped.waypoints_m)
        ax.plot(wp[:, 0], wp[:, 1], ":", color="tab:orange", lw=1.0, label="pedestrian path")
    base = np.asarray(trace.base, dtype=float).reshape(-1, 3)
    if len(base):
        mask, lo, g = swept_footprint_mask(base, rd.BASE_LENGTH_M, rd.BASE_WIDTH_M, 0.04)
        ny, nx = mask.shape
        ax.imshow(
            np.where(mask, 1.0, np.nan),
            origin="lower",
            extent=(lo[0] - g / 2, lo[0] + (nx - 0.5) * g, lo[1] - g / 2, lo[1] + (ny - 0.5) * g),
            cmap="Greys",
            vmin=0.0,
            vmax=4.0,
            alpha=0.5,
            zorder=2,
            interpolation="nearest",
        )
    targets = _xy(extras.get("all_targets") or trace.targets)
    if len(targets):
        ax.plot(
            targets[:, 0],
            targets[:, 1],
            ".",
            ms=3,
            color=DARK_YELLOW,
            label=r"$X_{B\ targets}$",
            zorder=3,
        )
    if len(base):
        ax.plot(base[:, 0], base[:, 1], "-", color="k", lw=1.6, label=r"$X_B$", zorder=5)
    ee = _xy(trace.ee_desired)
    if len(ee):
        ax.plot(
            ee[:, 0], ee[:, 1], "--", color="red", lw=1.2, label=r"$\hat{X}_{EE\ des}$", zorder=6
        )
    human = _xy(trace.human)
    if len(human):
        ax.plot(human[:, 0], human[:, 1], "-", color=PURPLE, lw=1.4, label=r"$X_H$", zorder=7)
    s, g = scenario.start, scenario.goal
    ax.plot(s.x_m, s.y_m, "o", mfc="none", mec="tab:green", ms=9, label="start", zorder=8)
    ax.plot(g.x_m, g.y_m, "*", color="tab:green", ms=13, label="goal", zorder=8)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.grid(True, lw=0.3)
    ax.legend(loc="best", fontsize=8, framealpha=0.85)
    ax.set_title(title or f"{scenario.name}: XY trajectories (grey: swept base footprint)")
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)


def _series(t: np.ndarray, values, idx: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    y = np.array(
        [np.nan if v is None else (v[idx] if idx is not None else v) for v in values], dtype=float
    )
    return t, y


def plot_timeseries(trace: RunTrace, path: Path, title: str | None = None) -> Path:
    """p_sat (a), k_ŷ and α_B (b) over time (Fig. 5), and |p_y| (Fig. 4c)."""
    t = np.asarray(trace.t_s, dtype=float)
    t = t - (t[0] if len(t) else 0.0)
    fig, axes = plt.subplots(3, 1, figsize=(8.0, 7.5), dpi=110, sharex=True)
    a, b, c = axes
    a.plot(*_series(t, trace.p_sat, 0), color="tab:blue", label=r"$p^{sat}_x$")
    a.plot(*_series(t, trace.p_sat, 1), color="tab:red", label=r"$p^{sat}_y$")
    a.axhline(0.0, color="0.5", lw=0.5)
    a.set_ylabel("[m]")
    a.set_title(r"(a) $\overrightarrow{p^{sat}}$")
    a.legend(fontsize=8, loc="upper right")
    b.plot(*_series(t, trace.k_y_n_per_m), color="tab:purple", label=r"$k_{\hat{y}}$")
    b.set_ylabel(r"$k_{\hat{y}}$ [N/m]", color="tab:purple")
    b2 = b.twinx()
    b2.plot(*_series(t, trace.alpha_base), color="tab:green", label=r"$\alpha_B$")
    b2.set_ylabel(r"$\alpha_B$", color="tab:green")
    b2.set_ylim(-0.05, 1.1)
    b.set_title(r"(b) $k_{\hat{y}}$ and $\alpha_B$")
    c.plot(t, abs_py_series(trace), color=PURPLE)
    c.set_ylabel(r"$|p_y|$ [m]")
    c.set_xlabel("time since the goal [s]")
    c.set_title(r"(c) lateral deviation $|p_y|$ of $\Sigma_H$ from $\Sigma_{H\ des}$")
    for ax in axes:
        ax.grid(True, lw=0.3)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return Path(path)
