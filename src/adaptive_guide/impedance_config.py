"""Parameters of the Cartesian impedance controller and a factory for the C++ controller.

Paper Sec. II-A/II-B and Sec. III-A (k_x = 1000 N/m, k_z = 500 N/m; k_y set by the adaptive
pulling, 0 N/m in the baseline).
"""

from __future__ import annotations

from dataclasses import dataclass

from adaptive_guide import robot_description as rd
from adaptive_guide.params import param


@dataclass(frozen=True)
class ImpedanceControllerParams:
    """config/cartesian_impedance_controller.yaml."""

    # first-order filter gain per 1 ms cycle toward stiffness and equilibrium targets (1 = none)
    filter_gain: float = param(0.01, lo=0.0, hi=1.0, lo_open=True)
    nullspace_stiffness_nm_per_rad: float = param(5.0, lo=0.0, hi=100.0)
    damping_ratio: float = param(1.0, lo=0.0, hi=5.0)  # zeta in d = 2 zeta sqrt(k)
    # Franka: 1 Nm per 1 ms cycle
    max_torque_rate_nm_per_s: float = param(1000.0, lo=0.0, lo_open=True)
    # initial k_x, k_y, k_z along a_x, a_y, a_z [N/m] (Sec. III-A) and rotational [Nm/rad]
    translational_stiffness_n_per_m: list[float] = param([1000.0, 0.0, 500.0], lo=0.0, hi=1e5)
    # 10 Nm/rad as franka_ros; with d = 2 zeta sqrt(k) and no rotor inertia in the model, the
    # wrist (0.005 kg m^2 about the flange) needs d dt / I < 2 at 1 kHz: k_rot <= ~25 Nm/rad
    rotational_stiffness_nm_per_rad: list[float] = param([10.0, 10.0, 10.0], lo=0.0, hi=1e4)
    min_translational_stiffness_n_per_m: float = param(0.0, lo=0.0)
    max_translational_stiffness_n_per_m: float = param(3000.0, lo=0.0)
    min_rotational_stiffness_nm_per_rad: float = param(0.0, lo=0.0)
    max_rotational_stiffness_nm_per_rad: float = param(25.0, lo=0.0)
    # below this horizontal motion of the equilibrium per cycle the ellipsoid axes are kept
    min_axis_step_m: float = param(1e-7, lo=0.0, hi=0.01)
    # bound of X_dot_d, the equilibrium's own velocity used in eq. 3
    max_desired_speed_mps: float = param(2.0, lo=0.0, hi=10.0)
    # bound of the filtered equilibrium's own motion in arm_link0 (the base carries it) [m/s]:
    # a set-point that jumps is approached at this speed (beyond the paper; docs/experiments.md)
    max_equilibrium_speed_mps: float = param(1.0, lo=0.0, hi=100.0, lo_open=True)
    # bound of the translational part of F_c (eq. 3), direction kept (issue 12): ISO/TS 15066
    # allows 140 N quasi-static on the hand; the person's pull can exceed the arm's force for a
    # moment (the handle's inertia), hence the margin (docs/experiments.md, "Force bound")
    max_force_n: float = param(120.0, lo=0.0, hi=140.0, lo_open=True)

    def __post_init__(self) -> None:
        if len(self.translational_stiffness_n_per_m) != 3:
            raise ValueError("translational_stiffness_n_per_m needs 3 values (k_x, k_y, k_z)")
        if len(self.rotational_stiffness_nm_per_rad) != 3:
            raise ValueError("rotational_stiffness_nm_per_rad needs 3 values")
        if self.max_translational_stiffness_n_per_m < self.min_translational_stiffness_n_per_m:
            raise ValueError("max_translational_stiffness_n_per_m < its minimum")
        if self.max_rotational_stiffness_nm_per_rad < self.min_rotational_stiffness_nm_per_rad:
            raise ValueError("max_rotational_stiffness_nm_per_rad < its minimum")


def make_controller(params: ImpedanceControllerParams | None = None, urdf_xml: str | None = None):
    """A configured C++ CartesianImpedanceController for arm_link0 -> ee_link."""
    from adaptive_guide.impedance import CartesianImpedanceController

    p = params or ImpedanceControllerParams()
    c = CartesianImpedanceController(urdf_xml or rd.urdf_xml(), rd.ARM_BASE_LINK, rd.EE_LINK)
    c.configure(
        filter_gain=p.filter_gain,
        nullspace_stiffness=p.nullspace_stiffness_nm_per_rad,
        damping_ratio=p.damping_ratio,
        max_torque_rate=p.max_torque_rate_nm_per_s,
        max_force_n=p.max_force_n,
    )
    c.set_stiffness_bounds(
        p.min_translational_stiffness_n_per_m,
        p.max_translational_stiffness_n_per_m,
        p.min_rotational_stiffness_nm_per_rad,
        p.max_rotational_stiffness_nm_per_rad,
    )
    c.set_min_axis_step(p.min_axis_step_m)
    c.set_max_desired_speed(p.max_desired_speed_mps)
    c.set_max_equilibrium_speed(p.max_equilibrium_speed_mps)
    c.set_stiffness(p.translational_stiffness_n_per_m, p.rotational_stiffness_nm_per_rad)
    return c
