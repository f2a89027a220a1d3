"""Virtual torques shaping (paper Sec. II-H, eqs. 18-24), ROS-free.

w connects X_B to X_B_target, expressed in the base frame (REP-105: x forward, y left, yaw
counter-clockwise about z up): |w| (eq. 18), w_x, w_y (eqs. 19-20), w_θ (eq. 21), and
τ_B^vir = (w_x F_x, w_y F_y, w_θ F_z) α_B (eqs. 22-24) with F_des = 80 N (Sec. III-A).

Eq. 21 reads w_θ = atan2(-w_y, w_x). In REP-105 a target to the left (w_y > 0) needs a positive
(counter-clockwise) μ_z to turn the base toward it, and atan2(-w_y, w_x) would be negative: the
minus sign belongs to a frame whose y axis points right (or whose yaw is clockwise-positive).
We keep the paper's meaning, "turn toward the target", and write it for REP-105:
w_θ = atan2(w_y, w_x), the target's bearing in base_link [rad]. A unit test pins the sign.

Additions, both off at |w| >= slowdown_radius_m (so with D1 >= slowdown_radius_m they only act
near the last target, the goal): inside ``slowdown_radius_m`` the torque is scaled by
|w| / slowdown_radius_m so the base settles on the goal instead of oscillating about it (the
unit vector of eqs. 19-20 keeps full force up to the goal), and within ``arrival_radius_m``
(including a zero-length w) the torque is exactly zero, never NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from adaptive_guide.geometry import Pose2D, rot2
from adaptive_guide.params import param


@dataclass(frozen=True)
class VirtualTorquesParams:
    """config/virtual_torques.yaml."""

    desired_force_x_n: float = param(80.0, lo=0.0, hi=1000.0)  # F^des_x (Sec. III-A)
    desired_force_y_n: float = param(80.0, lo=0.0, hi=1000.0)  # F^des_y
    desired_torque_z_nm_per_rad: float = param(40.0, lo=0.0, hi=1000.0)  # F^des_z (per rad of w_θ)
    arrival_radius_m: float = param(0.05, lo=0.0, hi=1.0)
    slowdown_radius_m: float = param(0.5, lo=0.0, hi=5.0)
    # node: publish rate, input timeouts, frames
    rate_hz: float = param(50.0, lo=1.0, hi=1000.0)
    target_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    alpha_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    odom_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    # the safety supervisor's /safety/alpha_limit (α_B <= limit): stale after this long; a
    # missing or stale limit is no limit unless require_alpha_limit, when it means stop
    alpha_limit_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    require_alpha_limit: bool = param(False)
    odom_frame: str = param("odom")
    base_frame: str = param("base_link")


def target_in_base(base: Pose2D, target: Pose2D) -> tuple[float, float]:
    """X^B_B_target(x, y): the target's position in the base frame [m] (both poses in odom)."""
    return rot2(target.x - base.x, target.y - base.y, -base.yaw)


def direction_vector(tx: float, ty: float) -> tuple[float, float, float, float]:
    """Eqs. 18-21 for the target at (tx, ty) in base_link: (|w|, w_x, w_y, w_θ).

    A zero-length (or non-finite) w gives (0, 0, 0, 0).
    """
    n = math.hypot(tx, ty)  # eq. 18
    if not math.isfinite(n) or n <= 1e-12:
        return (0.0, 0.0, 0.0, 0.0)
    wx, wy = tx / n, ty / n  # eqs. 19-20
    return (n, wx, wy, math.atan2(wy, wx))  # eq. 21 for REP-105 (module docstring)


def virtual_torques(
    tx: float, ty: float, alpha_b: float, params: VirtualTorquesParams
) -> tuple[float, float, float]:
    """Eqs. 22-24: τ_B^vir = (f_x [N], f_y [N], μ_z [N m]) for the target (tx, ty) in base_link.

    α_B is clamped to [0, 1]; a non-finite α_B gives zero torque.
    """
    if not math.isfinite(alpha_b):
        return (0.0, 0.0, 0.0)
    a = min(max(alpha_b, 0.0), 1.0)
    n, wx, wy, wth = direction_vector(tx, ty)
    if n <= params.arrival_radius_m:
        return (0.0, 0.0, 0.0)
    if params.slowdown_radius_m > 0.0:
        a *= min(1.0, n / params.slowdown_radius_m)
    return (
        wx * params.desired_force_x_n * a,  # eq. 22
        wy * params.desired_force_y_n * a,  # eq. 23
        wth * params.desired_torque_z_nm_per_rad * a,  # eq. 24
    )
