"""Closed loop in PyBullet (DIRECT): the arm torque-controlled at 1 kHz by the C++ controller,
gravity compensated by the test as a Franka does.

- A 10 cm step of the equilibrium converges with the overshoot that the damping law predicts.
  The paper's d_i = 2 zeta sqrt(k_i) assumes a unit mass: the damping ratio that the arm
  actually has follows from its Cartesian inertia Lambda = (J M^-1 J^T)^-1, so the prediction is
  the step response of the linearised 6-D Cartesian dynamics Lambda x'' + D x' + K x = 0.
- A lateral force yields a static displacement F / k_y (compliance along a_y), while the arm
  stays stiff along a_x.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from adaptive_guide.arm_sim import TorqueControlledArm
from adaptive_guide.impedance_config import ImpedanceControllerParams, make_controller


def linearised_overshoot(ctrl, q, axis: int, duration_s: float = 3.0) -> float:
    """Overshoot fraction of a unit step along Cartesian ``axis`` of Lambda x'' + D x' + K x = 0."""
    M = np.asarray(ctrl.mass_matrix_at(q))
    J = np.asarray(ctrl.jacobian_at(q))
    lam = np.linalg.inv(J @ np.linalg.solve(M, J.T))
    K, D = np.asarray(ctrl.cartesian_stiffness()), np.asarray(ctrl.cartesian_damping())
    A = np.block(
        [[np.zeros((6, 6)), np.eye(6)], [-np.linalg.solve(lam, K), -np.linalg.solve(lam, D)]]
    )
    phi = expm(A * 1e-3)
    x = np.zeros(12)
    x[axis] = -1.0  # error coordinates: start one unit short of the equilibrium
    peak = -1.0
    for _ in range(round(duration_s / 1e-3)):
        x = phi @ x
        peak = max(peak, x[axis])
    return peak


def make_arm(bullet, **overrides):
    pb, cid = bullet
    params = ImpedanceControllerParams(
        filter_gain=1.0,
        max_torque_rate_nm_per_s=1e9,  # the rate limit would shape the step; tested in C++
        **overrides,
    )
    ctrl = make_controller(params)
    ctrl.set_max_desired_speed(0.0)  # a step has no velocity to feed forward
    arm = TorqueControlledArm(pb, cid, ctrl)
    ctrl.reset_equilibrium(arm.state().q)
    return arm, ctrl


@pytest.mark.parametrize(("step_m", "rel_tol"), [(0.10, 0.25), (0.02, 0.05)])
def test_step_converges_with_predicted_overshoot(bullet, step_m, rel_tol):
    arm, ctrl = make_arm(
        bullet,
        translational_stiffness_n_per_m=[1000.0, 1000.0, 1000.0],
        damping_ratio=0.7,
        nullspace_stiffness_nm_per_rad=0.0,
    )
    s0 = arm.state()
    target = s0.ee_position + np.array([step_m, 0.0, 0.0])
    ctrl.set_equilibrium(target, s0.ee_quaternion_xyzw)
    arm.step()  # the first update applies K and D for this step
    predicted = linearised_overshoot(ctrl, s0.q, axis=0)
    states = arm.run(3.0)
    x = np.array([s.ee_position for s in states])
    overshoot = (x[:, 0].max() - target[0]) / step_m
    assert np.linalg.norm(x[-1] - target) < 0.01 * step_m  # converged
    assert overshoot == pytest.approx(predicted, rel=rel_tol)
    # the unit-mass reading of zeta = 0.7 would predict 4.6 %: the arm's inertia matters
    assert overshoot > 0.15


def test_lateral_compliance_along_a_y_and_stiff_along_a_x(bullet):
    k = np.array([1000.0, 200.0, 500.0])
    arm, ctrl = make_arm(
        bullet, translational_stiffness_n_per_m=k.tolist(), nullspace_stiffness_nm_per_rad=2.0
    )
    s0 = arm.state()
    # move the equilibrium 5 cm along the arm base's x over 0.5 s: a_x = +x, a_y = +y (eqs. 6-7)
    for i in range(1, 501):
        ctrl.set_equilibrium(s0.ee_position + [0.05 * i / 500, 0, 0], s0.ee_quaternion_xyzw)
        arm.step()
    U = np.asarray(ctrl.motion_axes())
    np.testing.assert_allclose(U[:, 0], [1, 0, 0], atol=1e-9)
    np.testing.assert_allclose(U[:, 1], [0, 1, 0], atol=1e-9)
    eq = s0.ee_position + [0.05, 0, 0]
    arm.run(1.0)

    _, R_arm = arm.arm_base_pose_world()
    force_n = 10.0

    def static_displacement(direction_arm):
        arm.external_force_world = R_arm @ (force_n * np.asarray(direction_arm, float))
        states = arm.run(3.0)
        arm.external_force_world = np.zeros(3)
        tail = np.array([s.ee_position for s in states[-500:]]).mean(axis=0)
        return tail - eq

    d_y = static_displacement([0, 1, 0])
    assert d_y[1] == pytest.approx(force_n / k[1], rel=0.10)  # F / k_y = 5 cm
    arm.run(2.0)
    d_x = static_displacement([1, 0, 0])
    assert d_x[0] == pytest.approx(force_n / k[0], rel=0.10)  # F / k_x = 1 cm
    assert abs(d_y[1]) > 4.0 * abs(d_x[0])  # compliant sideways, stiff along the motion


def test_pull_beyond_the_force_bound_makes_the_arm_yield(bullet):
    """Issue 12: a hand (a 400 N/m spring, 40 Ns/m) pulls the handle sideways with 120 N at
    first, against a controller bounded at 60 N: |F_c| (translational) never exceeds the bound,
    and the arm yields until the hand's pull is down to the bound (0.15 m), where the unbounded
    1000 N/m spring would have held the handle at 0.086 m with an 86 N pull."""
    bound_n, k_hand, d_hand, reach_m = 60.0, 400.0, 40.0, 0.30
    arm, ctrl = make_arm(
        bullet,
        translational_stiffness_n_per_m=[1000.0, 1000.0, 500.0],
        nullspace_stiffness_nm_per_rad=2.0,
        max_force_n=bound_n,
    )
    assert ctrl.max_force == bound_n
    s0 = arm.state()
    _, R_arm = arm.arm_base_pose_world()
    hand = s0.ee_position + [0.0, reach_m, 0.0]  # the hand's rest point, arm_link0
    force_c, pull = [], []
    prev = s0.ee_position
    for _ in range(1500):
        s = arm.state()
        f = k_hand * (hand - s.ee_position) - d_hand * (s.ee_position - prev) / arm.dt
        prev = s.ee_position
        arm.external_force_world = R_arm @ f
        arm.step()
        force_c.append(np.linalg.norm(np.asarray(ctrl.cartesian_force())[:3]))
        pull.append(np.linalg.norm(f))
    assert pull[0] == pytest.approx(k_hand * reach_m)  # 120 N: twice the bound
    assert max(force_c) <= bound_n + 1e-9
    assert ctrl.saturated_count > 500  # the bound binds
    d = arm.state().ee_position - s0.ee_position
    assert d[1] == pytest.approx(reach_m - bound_n / k_hand, abs=0.01)  # 0.15 m
    assert np.mean(pull[-200:]) == pytest.approx(bound_n, rel=0.05)
