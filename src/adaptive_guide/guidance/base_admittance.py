"""Cartesian admittance controller of the mobile base (paper Sec. II-C, eqs. 10-12), ROS-free.

Eq. 10, M_adm q̈ + D_adm q̇ = τ_vir + τ_ext with diagonal M_adm, D_adm over (x, y, yaw) in
base_link, discretized with q̈(t) = (q̇(t) - q̇(t-1)) / t_s as eq. 12:
q̇(t) = (M_adm / t_s + D_adm)^-1 (τ_vir(t) + τ_ext(t) + M_adm / t_s q̇(t-1)),
then bounded by the acceleration and velocity limits (the bounded value is the state of the next
step, so the integrator never winds up). The step response of eq. 12 is
q̇_k = τ/D (1 - (M / (M + D t_s))^k), which tends to eq. 10's τ/D (1 - exp(-D t / M)).

τ_ext is the person's wrench at the handle moved into base_link (:func:`wrench_to_base`) and
scaled per axis by ``external_wrench_gain``: by default only its x component is used (the person
holding back slows the base, as α_B does); the lateral force and the yaw moment are off by
default because they would push the base sideways off the collision-free path that the virtual
torques follow, toward where the person drifts (the case the adaptive pulling corrects).

Stale input (no virtual torques within the node's timeout): τ = 0 and the velocity is also held
under a linear envelope from its value at the moment the input went stale down to zero at
``stale_stop_time_s``, so the base is stopped within that time whatever M_adm / D_adm are.

Safety stop (``brake``, the safety supervisor's /safety/alpha_limit at 0, issue 12): eq. 12 is
suspended and every axis brakes linearly at ``stop_deceleration`` to zero, τ_vir and τ_ext
ignored (the person's push must not move a stopped base). α_B = 0 alone only removes the virtual
torque, and eq. 10's tail (M / D = 0.25 s) under the 1 m/s² bound takes 0.66 s from 0.5 m/s; at
1.5 m/s² the brake takes 0.30 s, so a fault stops the base within the 0.5 s budget.

Planner hold (``hold``, /obstacle_avoidance/hold true: the planner yields to a person, its TTC
guard stops, or its band is in collision; issue 11): eq. 12 is suspended the same way, every
axis ramps to zero at ``hold_deceleration`` (the bound of eq. 12's own deceleration,
max_acceleration, so the person on the handle is not yanked more than by a normal stop) and
stays there. Why not eq. 12 toward a held target: τ_ext (x gain 1) is the person's push, and a
held target gives τ_vir = 0 against it, so a guided person stepping into the handle moved the
held base on at 0.04-0.05 m/s, and turned it 0.5 rad, into the pedestrian it yielded to
(people_headon_hall_4m and people_group_three, oblivious, through ROS). The safety stop wins
over the hold (its deceleration).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from adaptive_guide import robot_description as rd
from adaptive_guide.params import param


@dataclass(frozen=True)
class BaseAdmittanceParams:
    """config/base_admittance.yaml. Triples are (x [m], y [m], yaw [rad]) in base_link."""

    sample_time_s: float = param(0.01, lo=0.0, hi=0.5, lo_open=True)  # t_s of eq. 12
    virtual_mass: list[float] = param([40.0, 40.0, 20.0], lo=0.0, hi=1e4)  # kg, kg, kg m^2
    virtual_damping: list[float] = param([160.0, 160.0, 40.0], lo=0.0, hi=1e5)  # N s/m, N m s
    max_velocity: list[float] = param([0.8, 0.5, 1.0], lo=0.0, hi=5.0)  # m/s, m/s, rad/s
    max_acceleration: list[float] = param([1.0, 1.0, 2.0], lo=0.0, hi=50.0, lo_open=True)
    use_external_wrench: bool = param(True)
    external_wrench_gain: list[float] = param([1.0, 0.0, 0.0], lo=0.0, hi=10.0)
    # node: input timeouts and the stop time once the virtual torques go stale
    input_timeout_s: float = param(0.3, lo=0.0, lo_open=True)
    wrench_timeout_s: float = param(0.3, lo=0.0, lo_open=True)
    stale_stop_time_s: float = param(1.0, lo=0.0, lo_open=True)
    # safety stop: brake at this bound per axis [m/s^2, m/s^2, rad/s^2] while the supervisor's
    # /safety/alpha_limit is at or below stop_alpha_limit (require_alpha_limit: also while it is
    # missing, i.e. older than alpha_limit_timeout_s; the bringup sets it with the supervisor)
    stop_deceleration: list[float] = param([1.5, 1.5, 3.0], lo=0.0, hi=50.0, lo_open=True)
    stop_alpha_limit: float = param(0.0, lo=0.0, hi=1.0)
    alpha_limit_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    require_alpha_limit: bool = param(False)
    # planner hold: ramp to zero at this bound per axis [m/s^2, m/s^2, rad/s^2] while
    # /obstacle_avoidance/hold is true and younger than hold_timeout_s (older: no hold; the
    # planner's targets then go stale too and the virtual torques' stale stop takes over)
    brake_on_hold: bool = param(True)
    hold_deceleration: list[float] = param([1.0, 1.0, 2.0], lo=0.0, hi=50.0, lo_open=True)
    hold_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    base_frame: str = param("base_link")
    # where a wrench given in base_link or arm_link0 axes acts (Franka O_F_ext_hat_K style: at
    # the handle, in the arm base's axes): ee_link in the default posture, refreshed from
    # /cartesian_impedance_controller/ee_pose when that is published [m, base_link]
    wrench_point_in_base_m: list[float] = param(
        [-rd.HANDLE_DISTANCE_M, 0.0, rd.HANDLE_HEIGHT_M], lo=-5.0, hi=5.0
    )

    def __post_init__(self) -> None:
        for name in (
            "virtual_mass",
            "virtual_damping",
            "max_velocity",
            "max_acceleration",
            "external_wrench_gain",
            "wrench_point_in_base_m",
            "stop_deceleration",
            "hold_deceleration",
        ):
            if len(getattr(self, name)) != 3:
                raise ValueError(f"{name} needs 3 values (x, y, yaw)")
        for m, d in zip(self.virtual_mass, self.virtual_damping, strict=True):
            if m / self.sample_time_s + d <= 0.0:
                raise ValueError("virtual_mass / sample_time_s + virtual_damping must be > 0")


def wrench_to_base(
    force: Sequence[float],
    torque: Sequence[float],
    rotation: np.ndarray,
    origin: Sequence[float],
) -> tuple[float, float, float]:
    """(f_x [N], f_y [N], μ_z [N m]) in base_link of a wrench given in the axes of a frame F.

    rotation: R_base_F (3x3); origin: the point where the force acts, in base_link [m] (F's
    origin, or the handle for a wrench in the arm base's axes). The moment about the base's z
    axis adds r × f.
    """
    f = rotation @ np.asarray(force, float)
    m = rotation @ np.asarray(torque, float)
    # (r x f)_z on floats: np.cross costs ~50 us a call at 100 Hz (the same products)
    ox, oy = float(origin[0]), float(origin[1])
    fx, fy = float(f[0]), float(f[1])
    return (fx, fy, float(m[2]) + (ox * fy - oy * fx))


class BaseAdmittance:
    """Eq. 12 with limits; call :meth:`step` every t_s."""

    def __init__(self, params: BaseAdmittanceParams):
        self.p = params
        self.ts = params.sample_time_s
        self.m = np.array(params.virtual_mass, float)
        self.d = np.array(params.virtual_damping, float)
        self.vmax = np.array(params.max_velocity, float)
        self.amax = np.array(params.max_acceleration, float)
        self.astop = np.array(params.stop_deceleration, float)
        self.ahold = np.array(params.hold_deceleration, float)
        self.gain = np.array(params.external_wrench_gain, float)
        if not params.use_external_wrench:
            self.gain[:] = 0.0
        self.v = np.zeros(3)
        self._stale_v0: np.ndarray | None = None
        self._stale_t = 0.0

    def reset(self) -> None:
        self.v[:] = 0.0
        self._stale_v0 = None

    def step(
        self,
        tau_vir: Sequence[float] | None,
        tau_ext: Sequence[float] | None = None,
        brake: bool = False,
        hold: bool = False,
    ) -> np.ndarray:
        """One period: the commanded (v_x [m/s], v_y [m/s], ω_z [rad/s]) in base_link.

        tau_vir None (stale or invalid input) starts/continues the stop; tau_ext None = zero.
        Non-finite components count as stale (virtual) or zero (external). ``brake``: the
        safety stop (module doc), a linear ramp to zero at stop_deceleration; ``hold``: the
        planner's hold, the same ramp at hold_deceleration (τ ignored in both).
        """
        if brake or hold:
            return self._ramp_to_zero(self.astop if brake else self.ahold)
        vir = None if tau_vir is None else np.asarray(tau_vir, float)
        if vir is not None and not np.all(np.isfinite(vir)):
            vir = None
        ext = np.zeros(3) if tau_ext is None else np.asarray(tau_ext, float) * self.gain
        if not np.all(np.isfinite(ext)):
            ext = np.zeros(3)
        if vir is None:
            tau = np.zeros(3)
            if self._stale_v0 is None:
                self._stale_v0, self._stale_t = np.abs(self.v), 0.0
            self._stale_t += self.ts
        else:
            tau = vir + ext
            self._stale_v0 = None
        mts = self.m / self.ts
        v = (tau + mts * self.v) / (mts + self.d)  # eq. 12
        dv = np.clip(v - self.v, -self.amax * self.ts, self.amax * self.ts)
        v = np.clip(self.v + dv, -self.vmax, self.vmax)
        if self._stale_v0 is not None:
            envelope = self._stale_v0 * max(0.0, 1.0 - self._stale_t / self.p.stale_stop_time_s)
            v = np.clip(v, -envelope, envelope)
        v[np.abs(v) < 1e-6] = 0.0
        self.v = v
        return v.copy()

    def _ramp_to_zero(self, decel: np.ndarray) -> np.ndarray:
        """Each axis |v| down by decel * t_s (a linear ramp to rest, τ ignored); the stale
        envelope is dropped (the ramp is the stricter bound)."""
        self._stale_v0 = None
        mag = np.maximum(np.abs(self.v) - decel * self.ts, 0.0)
        self.v = np.sign(self.v) * mag
        self.v[np.abs(self.v) < 1e-6] = 0.0
        return self.v.copy()

    @property
    def stopped(self) -> bool:
        return bool(np.all(self.v == 0.0))


def quat_to_matrix(q: Sequence[float]) -> np.ndarray:
    """R (3x3) of a unit (x, y, z, w) quaternion (e.g. a tf2 transform's rotation)."""
    x, y, z, w = q
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def urdf_fixed_transform(urdf_xml: str, parent: str, child: str) -> tuple[np.ndarray, np.ndarray]:
    """(R_parent_child, child origin in parent [m]) along a chain of fixed URDF joints.

    Raises ValueError if ``child`` is not below ``parent`` through fixed joints only.
    """
    import xml.etree.ElementTree as ET

    from adaptive_guide.robot_description import fixed_link_pose

    pos, rot = fixed_link_pose(child, ET.fromstring(urdf_xml), parent)
    return rot, pos


def step_response(tau: float, m: float, d: float, t_s: float, k: int) -> tuple[float, float]:
    """(discrete eq. 12, continuous eq. 10) velocity after k steps of constant τ from rest."""
    discrete = tau / d * (1.0 - (m / (m + d * t_s)) ** k)
    continuous = tau / d * (1.0 - math.exp(-d * k * t_s / m))
    return discrete, continuous
