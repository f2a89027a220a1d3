"""Base admittance (Sec. II-C, eqs. 10-12): step response, limits, stale input, wrench."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from adaptive_guide.guidance.base_admittance import (
    BaseAdmittance,
    BaseAdmittanceParams,
    step_response,
    wrench_to_base,
)
from adaptive_guide.params import load_yaml

CONFIG = Path(__file__).resolve().parents[2] / "config" / "base_admittance.yaml"
P = BaseAdmittanceParams()
FREE = replace(P, max_velocity=[5.0, 5.0, 5.0], max_acceleration=[50.0, 50.0, 50.0])


def test_step_response_matches_eq_12_and_the_first_order_response_of_eq_10():
    a = BaseAdmittance(FREE)
    tau = np.array([40.0, -20.0, 8.0])
    m, d, ts = np.array(FREE.virtual_mass), np.array(FREE.virtual_damping), FREE.sample_time_s
    vs = np.array([a.step(tau) for _ in range(1000)])
    for k in (1, 10, 25, 100, 300):
        for i in range(3):
            disc, cont = step_response(tau[i], m[i], d[i], ts, k)
            assert vs[k - 1, i] == pytest.approx(disc, rel=1e-9)
            # backward Euler lags the analytic response by at most ~ t_s / T of the step
            assert abs(vs[k - 1, i] - cont) <= abs(tau[i] / d[i]) * d[i] * ts / m[i] + 1e-12
    assert vs[-1] == pytest.approx(tau / d, rel=1e-5)  # steady state τ / D_adm
    # time constant M / D: 63.2 % after T (x: 40 / 160 = 0.25 s = 25 steps)
    assert vs[24, 0] / (tau[0] / d[0]) == pytest.approx(1 - math.exp(-1), abs=0.01)


def test_velocity_and_acceleration_limits():
    a = BaseAdmittance(P)
    v1 = a.step([1000.0, 0.0, 0.0])
    assert v1[0] == pytest.approx(P.max_acceleration[0] * P.sample_time_s)
    for _ in range(500):
        v = a.step([1000.0, -1000.0, 1000.0])
    assert v == pytest.approx([0.8, -0.5, 1.0])


def test_stale_input_stops_within_the_stop_time():
    a = BaseAdmittance(replace(FREE, virtual_mass=[400.0, 400.0, 400.0]))  # T = 2.5 s: slow
    for _ in range(400):
        a.step([80.0, 0.0, 20.0])
    assert a.v[0] > 0.3
    n = round(P.stale_stop_time_s / P.sample_time_s)
    vs = [a.step(None) for _ in range(n)]
    assert vs[n // 2][0] <= 0.5 * vs[0][0] / (1 - 1 / n) + 1e-9  # under the linear envelope
    assert np.all(vs[-1] == 0.0) and a.stopped
    assert np.all(a.step([float("nan"), 0.0, 0.0]) == 0.0)  # NaN counts as stale


def test_external_wrench_gain_and_switch():
    a = BaseAdmittance(FREE)
    for _ in range(400):
        v = a.step([0.0, 0.0, 0.0], [-32.0, 50.0, 10.0])
    assert v == pytest.approx([-32.0 / 160.0, 0.0, 0.0], abs=1e-6)  # only x by default
    b = BaseAdmittance(replace(FREE, use_external_wrench=False))
    assert np.all(b.step([0.0, 0.0, 0.0], [-32.0, 50.0, 10.0]) == 0.0)


def test_wrench_moved_into_base_link():
    # the handle at (-0.8, 0, 0.94); a frame yawed by pi (as arm_link0); the person pulls
    # back (+x of the yawed frame = -x of the base) with 10 N and 5 N to the base's left
    rot = np.array([[-1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]])
    fx, fy, mz = wrench_to_base([10.0, -5.0, 0.0], [0.0, 0.0, 1.0], rot, [-0.8, 0.0, 0.94])
    assert (fx, fy) == pytest.approx((-10.0, 5.0))
    assert mz == pytest.approx(1.0 + (-0.8) * 5.0)  # r x f about z: x f_y - y f_x


def test_config_file():
    assert load_yaml(BaseAdmittanceParams, CONFIG) == P
    with pytest.raises(ValueError):
        BaseAdmittanceParams(virtual_mass=[1.0, 1.0])


def test_arm_base_pose_from_the_urdf():
    from adaptive_guide import robot_description as rd
    from adaptive_guide.guidance.base_admittance import urdf_fixed_transform

    rot, pos = urdf_fixed_transform(rd.urdf_xml(), rd.BASE_LINK, rd.ARM_BASE_LINK)
    assert pos == pytest.approx([-0.20, 0.0, 0.581], abs=1e-9)
    assert rot == pytest.approx(np.diag([-1.0, -1.0, 1.0]), abs=1e-9)  # yawed by pi
    with pytest.raises(ValueError):
        urdf_fixed_transform(rd.urdf_xml(), rd.BASE_LINK, rd.EE_LINK)  # through revolute joints


def test_the_safety_brake_ramps_down_at_the_stop_deceleration_and_ignores_the_push():
    from adaptive_guide.guidance.base_admittance import BaseAdmittance, BaseAdmittanceParams

    p = BaseAdmittanceParams()
    adm = BaseAdmittance(p)
    adm.v[:] = [0.5, -0.2, 0.4]
    vs = [adm.step((80.0, 0.0, 0.0), (30.0, 0.0, 0.0), brake=True) for _ in range(40)]
    a = p.stop_deceleration
    assert vs[0] == pytest.approx([0.5 - a[0] * 0.01, -0.2 + a[1] * 0.01, 0.4 - a[2] * 0.01])
    k = next(i for i, v in enumerate(vs) if v[0] == 0.0)
    assert (k + 1) * p.sample_time_s == pytest.approx(0.5 / a[0], abs=0.011)  # 0.33 s
    assert all(np.all(v == 0.0) for v in vs[k + 1 :])  # stays at rest despite 110 N of push


def test_the_step_brakes_on_a_zero_or_bad_limit_and_when_a_required_limit_is_missing():
    from dataclasses import replace

    from adaptive_guide.guidance.base_admittance import BaseAdmittanceParams
    from adaptive_guide.guidance.steps import BaseAdmittanceStep

    step = BaseAdmittanceStep(BaseAdmittanceParams())
    assert not step.brake(0.0)  # no supervisor configured: no limit, no brake
    step.on_alpha_limit(0.0, 0.3)
    assert not step.brake(0.1)  # slow is not a stop
    step.on_alpha_limit(0.2, 0.0)
    assert step.brake(0.3)
    step.on_alpha_limit(0.4, float("nan"))
    assert step.brake(0.5)  # garbage: the safe side
    req = BaseAdmittanceStep(replace(BaseAdmittanceParams(), require_alpha_limit=True))
    assert req.brake(0.0)  # required and never seen
    req.on_alpha_limit(0.0, 1.0)
    assert not req.brake(0.4) and req.brake(0.6)  # stale after alpha_limit_timeout_s = 0.5 s


def test_a_planner_hold_ramps_to_rest_at_the_hold_deceleration_and_ignores_the_push():
    """/obstacle_avoidance/hold (issue 11): from 0.5 m/s the base ramps down at
    hold_deceleration (1 m/s^2: as eq. 12's own bound, no yank) and stands while the guided
    person pushes the handle with 40 N (eq. 12 without the hold: that push drives the base at
    0.25 m/s, into the pedestrian it yields to)."""
    p = BaseAdmittanceParams()
    push = (40.0, 0.0, 0.0)
    held, free = BaseAdmittance(p), BaseAdmittance(p)
    held.v[:] = free.v[:] = [0.5, 0.0, 0.3]
    vs = np.array([held.step((0.0, 0.0, 0.0), push, hold=True) for _ in range(300)])
    a = np.array(p.hold_deceleration)
    steps = np.abs(np.diff(np.vstack([[0.5, 0.0, 0.3], vs]), axis=0))
    assert np.all(steps <= a * p.sample_time_s + 1e-12)  # never faster than the bound
    k = next(i for i, v in enumerate(vs) if v[0] == 0.0)
    assert (k + 1) * p.sample_time_s == pytest.approx(0.5 / a[0], abs=0.011)  # 0.5 s
    assert np.all(vs[k + 1 :] == 0.0)  # stands for 2.5 s against the push
    for _ in range(300):
        v = free.step((0.0, 0.0, 0.0), push)
    assert v[0] == pytest.approx(40.0 / p.virtual_damping[0], abs=1e-3)  # 0.25 m/s: pushed on
    # the hold ends: eq. 12 goes on from rest, bounded by max_acceleration
    v1 = held.step((80.0, 0.0, 0.0), push)
    assert 0.0 < v1[0] <= p.max_acceleration[0] * p.sample_time_s + 1e-12


def test_the_step_holds_on_a_fresh_true_hold_only_and_the_safety_brake_wins():
    from adaptive_guide.guidance.steps import BaseAdmittanceStep

    step = BaseAdmittanceStep(BaseAdmittanceParams())
    assert not step.hold(0.0)  # never heard of a planner: no hold
    step.on_hold(0.0, True)
    assert step.hold(0.4) and not step.hold(0.6)  # stale after hold_timeout_s = 0.5 s
    step.on_hold(1.0, False)
    assert not step.hold(1.1)
    step.on_hold(2.0, True)
    step.on_virtual_torques(2.0, (80.0, 0.0, 0.0))
    step.core.v[:] = [0.5, 0.0, 0.0]
    v = step.step(2.0)
    assert step.holding and not step.braking
    assert v[0] == pytest.approx(0.5 - 1.0 * 0.01)  # hold_deceleration, τ_vir ignored
    step.on_alpha_limit(2.0, 0.0)
    v = step.step(2.01)
    assert step.braking and not step.holding
    assert v[0] == pytest.approx(0.49 - 1.5 * 0.01)  # the safety stop's stop_deceleration
    off = BaseAdmittanceStep(replace(BaseAdmittanceParams(), brake_on_hold=False))
    off.on_hold(0.0, True)
    assert not off.hold(0.1)


def test_hold_deceleration_needs_three_positive_values():
    with pytest.raises(ValueError, match="hold_deceleration"):
        replace(P, hold_deceleration=[1.0, 1.0])
    from adaptive_guide.params import ParamError, from_mapping

    with pytest.raises(ParamError, match=r"base_admittance/hold_deceleration\[1\]: 0.0 is below"):
        from_mapping(
            BaseAdmittanceParams, {"hold_deceleration": [1.0, 0.0, 1.0]}, "base_admittance"
        )
