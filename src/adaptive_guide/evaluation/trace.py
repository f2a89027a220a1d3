"""The run trace of a guided walk (both lanes fill it) and its array form, ROS-free.

The bringup fills a :class:`RunTrace` from the topics of a ROS run, the experiments from the
in-process emulator; :func:`adaptive_guide.evaluation.report.compute_report` turns it into the
report's figures. :func:`trace_to_arrays` / :func:`trace_from_arrays` store it as ``.npz``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass
class RunTrace:
    """Time series of one run, all planar poses in odom (x [m], y [m], yaw [rad])."""

    t_s: list[float] = field(default_factory=list)
    base: list[tuple[float, float, float]] = field(default_factory=list)
    human: list[tuple[float, float] | None] = field(default_factory=list)  # ground truth Σ_H
    human_desired: list[tuple[float, float, float] | None] = field(default_factory=list)
    ee_desired: list[tuple[float, float] | None] = field(default_factory=list)  # X̂_EE_des
    hand_force_n: list[float] = field(default_factory=list)
    clearance_m: list[float] = field(default_factory=list)  # min over base, arm, person
    p_sat: list[tuple[float, float] | None] = field(default_factory=list)
    k_y_n_per_m: list[float | None] = field(default_factory=list)
    alpha_base: list[float | None] = field(default_factory=list)
    targets: list[tuple[float, float]] = field(default_factory=list)  # X_B_targets (last set)

    def add(
        self,
        t_s: float,
        base: tuple[float, float, float],
        human: tuple[float, float] | None,
        human_desired: tuple[float, float, float] | None,
        ee_desired: tuple[float, float] | None,
        hand_force_n: float,
        clearance_m: float,
        p_sat: tuple[float, float] | None = None,
        k_y_n_per_m: float | None = None,
        alpha_base: float | None = None,
    ) -> None:
        """Append one sample."""
        self.t_s.append(float(t_s))
        self.base.append(tuple(map(float, base)))
        self.human.append(None if human is None else (float(human[0]), float(human[1])))
        self.human_desired.append(
            None if human_desired is None else tuple(map(float, human_desired))
        )
        self.ee_desired.append(
            None if ee_desired is None else (float(ee_desired[0]), float(ee_desired[1]))
        )
        self.hand_force_n.append(float(hand_force_n))
        self.clearance_m.append(float(clearance_m))
        self.p_sat.append(None if p_sat is None else (float(p_sat[0]), float(p_sat[1])))
        self.k_y_n_per_m.append(None if k_y_n_per_m is None else float(k_y_n_per_m))
        self.alpha_base.append(None if alpha_base is None else float(alpha_base))


def _rows_array(rows, width: int) -> np.ndarray:
    return np.array(
        [[np.nan] * width if r is None else list(r) for r in rows], dtype=float
    ).reshape(-1, width)


def _values_array(vals) -> np.ndarray:
    return np.array([np.nan if v is None else v for v in vals], dtype=float)


def trace_to_arrays(trace: RunTrace) -> dict[str, np.ndarray]:
    """The trace as float arrays (NaN for a missing sample) for ``np.savez``."""
    return {
        "t_s": np.asarray(trace.t_s, dtype=float),
        "base": _rows_array(trace.base, 3),
        "human": _rows_array(trace.human, 2),
        "human_desired": _rows_array(trace.human_desired, 3),
        "ee_desired": _rows_array(trace.ee_desired, 2),
        "hand_force_n": _values_array(trace.hand_force_n),
        "clearance_m": _values_array(trace.clearance_m),
        "p_sat": _rows_array(trace.p_sat, 2),
        "k_y_n_per_m": _values_array(trace.k_y_n_per_m),
        "alpha_base": _values_array(trace.alpha_base),
        "targets": np.asarray(trace.targets, dtype=float).reshape(-1, 2),
    }


def trace_from_arrays(data) -> RunTrace:
    """Inverse of :func:`trace_to_arrays` (NaN rows become None)."""

    def rows(a):
        return [None if np.isnan(r).any() else tuple(float(v) for v in r) for r in a]

    def vals(a):
        return [None if np.isnan(v) else float(v) for v in a]

    tr = RunTrace()
    tr.t_s = [float(v) for v in data["t_s"]]
    tr.base = [tuple(float(v) for v in r) for r in data["base"]]
    tr.human = rows(data["human"])
    tr.human_desired = rows(data["human_desired"])
    tr.ee_desired = rows(data["ee_desired"])
    tr.hand_force_n = [float(v) for v in data["hand_force_n"]]
    tr.clearance_m = [float(v) for v in data["clearance_m"]]
    tr.p_sat = rows(data["p_sat"])
    tr.k_y_n_per_m = vals(data["k_y_n_per_m"])
    tr.alpha_base = vals(data["alpha_base"])
    tr.targets = [tuple(float(v) for v in r) for r in data["targets"]]
    return tr
