"""The guidance nodes' per-cycle steps (guidance.steps): staleness, frames, the odom lookup,
safe outputs on missing inputs, and numbers equal to calling the cores directly."""

import math
from dataclasses import replace

import numpy as np
import pytest

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.adaptive_pulling import AdaptivePulling, AdaptivePullingParams
from adaptive_guide.guidance.base_admittance import (
    BaseAdmittance,
    BaseAdmittanceParams,
    quat_to_matrix,
    urdf_fixed_transform,
    wrench_to_base,
)
from adaptive_guide.guidance.human_guidance import HumanGuidance, HumanGuidanceParams
from adaptive_guide.guidance.steps import (
    AdaptivePullingStep,
    ArmMount,
    BaseAdmittanceStep,
    HumanGuidanceStep,
    Input,
    VirtualTorquesStep,
    to_odom,
)
from adaptive_guide.guidance.virtual_torques import (
    VirtualTorquesParams,
    target_in_base,
    virtual_torques,
)

HG, AP, VT, BA = (
    HumanGuidanceParams(),
    AdaptivePullingParams(),
    VirtualTorquesParams(),
    BaseAdmittanceParams(),
)


# -- Input ---------------------------------------------------------------------------------


def test_input_is_fresh_within_its_timeout_and_stale_both_ways():
    i: Input[float] = Input(0.5)
    assert i.fresh(0.0) is None  # nothing yet
    i.set(3.0, 10.0, "odom")
    assert i.fresh(10.0) == 3.0 and i.frame_id == "odom"
    assert i.fresh(10.5) == 3.0  # exactly the timeout: still fresh
    assert i.fresh(10.5001) is None  # older than the timeout
    assert i.fresh(9.6) == 3.0  # clock slightly behind the arrival: fresh
    assert i.fresh(9.4) is None  # time ran back by more than the timeout (sim restart)
    i.set(None, 11.0)  # an invalid value clears it at once
    assert i.fresh(11.0) is None


# -- human_guidance --------------------------------------------------------------------------


def test_human_guidance_step_equals_the_core_and_holds_without_odom():
    step, core = HumanGuidanceStep(HG), HumanGuidance(HG)
    targets = [Pose2D(0.1 * i, 0.0, 0.0) for i in range(60)]
    assert step.set_targets(targets, "odom") is None
    core.set_targets(targets)
    assert step.step(0.0) is None  # no /odom yet: nothing is published
    for k in range(50):
        t, base, y = 0.02 * k, Pose2D(0.01 * k, 0.002 * k, 0.01), 0.03 * math.sin(k)
        assert step.on_odom(t, base, "odom") is None
        step.on_y_adaptive(t, y)
        assert step.step(t + 0.01) == core.update(base, y)
    # y_A_adaptive stale: no shift (0), odom still fresh
    t = 0.02 * 49 + HG.y_adaptive_timeout_s + 0.1
    step.on_odom(t, base)
    assert step.step(t) == core.update(base, 0.0)
    # odom stale: hold (None) so downstream inputs age out and the base stops
    assert step.step(t + HG.odom_timeout_s + 0.01) is None


def test_human_guidance_step_rejects_bad_odom_and_other_frames():
    step = HumanGuidanceStep(HG)
    assert "non-finite" in step.on_odom(0.0, Pose2D(math.nan, 0.0, 0.0))
    assert "non-finite" in step.on_odom(0.0, None)
    assert "map" in step.on_odom(0.0, Pose2D(1.0, 2.0, 0.0), "map")
    assert step.odom.fresh(0.0) is None
    assert step.set_targets([Pose2D(5.0, 0.0, 0.0)], "map") is not None
    assert step.core.selector.targets == []
    assert step.on_odom(0.0, Pose2D(1.0, 2.0, 0.0), "") is None  # no frame: taken as odom
    out = step.step(0.0)
    assert out.base_target == Pose2D(1.0, 2.0, 0.0)  # no targets: the base's own pose


# -- adaptive_pulling ------------------------------------------------------------------------


def test_to_odom_is_the_base_pose_applied_to_the_point():
    for base, h in [
        (Pose2D(1.0, 2.0, 0.0), (0.5, -0.3)),
        (Pose2D(-3.0, 0.5, math.pi / 2), (1.0, 0.0)),
        (Pose2D(0.3, -0.2, 2.5), (-0.8, 0.4)),
    ]:
        assert to_odom(base, h) == pytest.approx(base.transform_point(*h), abs=1e-12)
    assert to_odom(Pose2D(-3.0, 0.5, math.pi / 2), (1.0, 0.0)) == pytest.approx((-3.0, 1.5))


def test_adaptive_pulling_step_moves_a_base_link_person_into_odom_at_its_stamp():
    step, core = AdaptivePullingStep(AP), AdaptivePulling(AP)
    for k in range(11):  # the base drives along +x at 1 m/s, facing +y, /odom at 100 Hz
        step.on_odom(0.01 * k, 0.01 * k, Pose2D(0.01 * k, 0.0, math.pi / 2))
    desired = Pose2D(0.0, -1.2, math.pi / 2)
    step.on_desired(0.1, desired, "odom")
    # Σ_H 1.2 m behind the base (base_link -x), stamped 0.05 s: base at x = 0.05 then
    assert step.on_human(0.1, 0.05, (-1.2, 0.0), "base_link") is None
    assert step.human.fresh(0.1) == pytest.approx((0.05, -1.2))
    out = step.step(0.1)
    assert step.missing is None
    assert out == core.update(step.human.fresh(0.1), (desired.x, desired.y), desired.yaw)
    assert out.valid and out.p_sat == pytest.approx((0.0, 0.05))  # Σ_H 5 cm right of Σ_H_des
    # in odom: used as is; no frame: base_link, at the stamp
    assert step.on_human(0.1, 0.0, (2.0, 3.0), "odom") is None
    assert step.human.fresh(0.1) == (2.0, 3.0)


def test_adaptive_pulling_step_uses_the_configured_odom_tolerance():
    p = replace(AP, odom_stamp_tolerance_s=0.2, odom_buffer_s=2.0)
    step = AdaptivePullingStep(p)
    assert step.odom_buf.max_age_s == 2.0
    step.on_odom(1.0, 1.0, Pose2D(0.0, 0.0, 0.0))
    step.on_odom(1.1, 1.1, Pose2D(0.1, 0.0, 0.0))
    assert step.on_human(1.1, 1.29, (-1.0, 0.0), "") is None  # 0.19 s past the newest
    assert step.human.fresh(1.1) == pytest.approx((-0.9, 0.0))
    reason = step.on_human(1.1, 1.31, (-1.0, 0.0), "base_link")  # 0.21 s: no base pose
    assert reason == "no base pose at the /human_pose stamp"
    assert step.on_human(1.1, 0.85, (-1.0, 0.0), "base_link") is None  # 0.15 s before
    assert step.human.fresh(1.1) == pytest.approx((-1.0, 0.0))  # the oldest sample's pose


def test_adaptive_pulling_step_loses_the_person_safely():
    step = AdaptivePullingStep(AP)
    lost = AdaptivePulling(AP).lost()
    assert step.step(0.0) == lost and step.missing == "Σ_H"  # nothing yet: α_B = 0
    step.on_odom(0.0, 0.0, Pose2D(0.0, 0.0, 0.0))
    assert step.on_human(0.0, 0.0, (-1.2, 0.0), "base_link") is None  # stamp 0: newest odom
    assert step.step(0.0) == lost and step.missing == "Σ_H_des"
    assert step.on_desired(0.0, Pose2D(-1.2, 0.0, 0.0), "map") is not None  # ignored
    step.on_desired(0.0, Pose2D(-1.2, 0.0, 0.0), "odom")
    assert step.step(0.0).alpha_b == 1.0 and step.missing is None
    assert step.step(AP.human_timeout_s + 0.01) == lost  # Σ_H stale: the base stops
    assert "person lost" in step.on_human(0.1, 0.1, (math.nan, 0.0), "odom")
    assert step.step(0.1) == lost and step.missing == "Σ_H"
    assert "ignored" in step.on_human(0.1, 0.1, (1.0, 0.0), "laser")
    step.on_odom(0.2, 0.2, Pose2D(math.inf, 0.0, 0.0))  # non-finite odom: not buffered
    assert len(step.odom_buf) == 1


# -- virtual_torques -------------------------------------------------------------------------


def test_virtual_torques_step_equals_eqs_18_24_and_zero_when_stale():
    step = VirtualTorquesStep(VT)
    assert step.step(0.0) == (0.0, 0.0, 0.0)
    assert step.missing == ["target", "alpha_B", "odom"]
    base, target = Pose2D(1.0, 1.0, 0.3), Pose2D(2.0, 1.5, 0.0)
    step.on_odom(0.0, base)
    assert step.on_target(0.0, target, "odom") is None
    step.on_alpha(0.0, 0.7)
    tau = step.step(0.1)
    assert step.missing == []
    assert tau == virtual_torques(*target_in_base(base, target), 0.7, VT)
    assert tau[0] > 0 and tau[2] > 0  # ahead and to the left: forward, turn left
    assert step.step(0.1 + VT.alpha_timeout_s) == (0.0, 0.0, 0.0)  # α_B stale
    assert step.missing == ["target", "alpha_B", "odom"]


def test_virtual_torques_step_target_in_base_link_needs_no_odom():
    step = VirtualTorquesStep(VT)
    assert step.on_target(0.0, Pose2D(2.0, 0.0, 0.0), "base_link") is None
    step.on_alpha(0.0, 1.0)
    assert step.step(0.0) == virtual_torques(2.0, 0.0, 1.0, VT) == (80.0, 0.0, 0.0)
    assert step.on_target(0.0, Pose2D(2.0, 0.0, 0.0), "map") is not None


# -- base_admittance -------------------------------------------------------------------------


def _arm() -> ArmMount:
    return ArmMount.from_urdf(rd.urdf_xml(), rd.BASE_LINK, rd.ARM_BASE_LINK)


def _vt_walking(params: VirtualTorquesParams, alpha_b: float = 0.6) -> VirtualTorquesStep:
    """A step with a target 2 m ahead in base_link and α_B, all fresh at t = 0."""
    step = VirtualTorquesStep(params)
    step.on_target(0.0, Pose2D(2.0, 0.0, 0.0), "base_link")
    step.on_alpha(0.0, alpha_b)
    return step


def test_virtual_torques_step_applies_alpha_b_at_most_the_safety_limit():
    step = _vt_walking(VT, 0.6)
    assert step.step(0.0) == (80.0 * 0.6, 0.0, 0.0)  # no limit yet: today's output
    assert step.on_alpha_limit(0.0, 0.25) is None
    assert step.step(0.1) == (80.0 * 0.25, 0.0, 0.0) and step.limited
    assert step.on_alpha_limit(0.1, 0.9) is None  # a limit above α_B changes nothing
    assert step.step(0.2) == (80.0 * 0.6, 0.0, 0.0) and not step.limited
    assert step.on_alpha_limit(0.2, 0.0) is None
    assert step.step(0.3) == (0.0, 0.0, 0.0) and step.missing == []
    # out of range: clamped to [0, 1]
    step.on_alpha_limit(0.3, -2.0)
    assert step.step(0.3) == (0.0, 0.0, 0.0)
    step.on_alpha_limit(0.3, 7.0)
    assert step.step(0.3) == (80.0 * 0.6, 0.0, 0.0)


def test_virtual_torques_step_non_finite_limit_is_a_stop():
    step = _vt_walking(VT, 0.6)
    for bad in (math.nan, math.inf, -math.inf):
        reason = step.on_alpha_limit(0.0, bad)
        assert reason is not None and "treated as 0" in reason
        assert step.step(0.0) == (0.0, 0.0, 0.0)


def test_virtual_torques_step_stale_limit_is_no_limit_unless_required():
    step = _vt_walking(VT, 0.6)
    step.on_alpha_limit(0.0, 0.0)
    assert step.step(0.4) == (0.0, 0.0, 0.0)  # fresh: stop
    step.on_alpha(0.6, 0.6), step.on_target(0.6, Pose2D(2.0, 0.0, 0.0), "base_link")
    assert step.step(0.6) == (48.0, 0.0, 0.0)  # 0.6 s > 0.5 s: stale, no limit (not required)
    required = replace(VT, require_alpha_limit=True)
    step = _vt_walking(required, 0.6)
    assert step.step(0.0) == (0.0, 0.0, 0.0)  # supervisor never heard: stop
    assert step.missing == ["alpha_limit"]
    step.on_alpha_limit(0.0, 1.0)
    assert step.step(0.1) == (48.0, 0.0, 0.0) and step.missing == []
    step.on_alpha(0.55, 0.6), step.on_target(0.55, Pose2D(2.0, 0.0, 0.0), "base_link")
    assert step.step(0.55) == (0.0, 0.0, 0.0)  # supervisor went silent: stop
    assert step.missing == ["alpha_limit"]


def test_base_admittance_step_equals_the_core_with_the_wrench_at_the_handle():
    arm = _arm()
    step, core = BaseAdmittanceStep(BA, arm), BaseAdmittance(BA)
    r, o = urdf_fixed_transform(rd.urdf_xml(), rd.BASE_LINK, rd.ARM_BASE_LINK)
    np.testing.assert_array_equal(arm.rotation, r)
    ee = (0.8, 0.1, 0.36)  # the handle in arm_link0
    f, m = (-10.0, 4.0, 1.0), (0.0, 0.0, 0.5)
    step.on_ee_pose(ee, rd.ARM_BASE_LINK)
    point = r @ np.array(ee) + o
    np.testing.assert_allclose(step.point, point)
    for k in range(20):
        tau_vir = (40.0, 5.0, 2.0)
        assert step.on_virtual_torques(0.01 * k, tau_vir, "base_link") is None
        assert step.on_wrench(0.01 * k, f, m, rd.ARM_BASE_LINK) is None
        v = step.step(0.01 * k)
        np.testing.assert_array_equal(v, core.step(tau_vir, wrench_to_base(f, m, r, point)))
    assert not step.vir_stale and v[0] > 0


def test_base_admittance_step_stops_on_stale_torques_and_drops_unknown_wrenches():
    step = BaseAdmittanceStep(BA, _arm(), lookup=lambda frame: None)
    for k in range(100):
        step.on_virtual_torques(0.01 * k, (80.0, 0.0, 0.0))
        v0 = step.step(0.01 * k)
    assert v0[0] > 0.3
    assert "ignored" in step.on_virtual_torques(1.0, (80.0, 0.0, 0.0), "odom")
    # no τ_vir for longer than input_timeout_s: the stop envelope reaches 0 in stale_stop_time_s
    t = 0.99 + BA.input_timeout_s + 0.01
    n = int(round(BA.stale_stop_time_s / BA.sample_time_s))
    vs = [step.step(t + 0.01 * i) for i in range(n + 1)]
    assert step.vir_stale and vs[0][0] < v0[0] and np.all(vs[-1] == 0.0) and step.core.stopped
    reason = step.on_wrench(3.0, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), "ee_link")
    assert reason is not None and step.ext.fresh(3.0) is None  # lookup failed: τ_ext = 0


def test_base_admittance_step_resolves_other_frames_through_the_lookup():
    rot = quat_to_matrix((0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))  # yaw 90°
    np.testing.assert_allclose(rot, [[0, -1, 0], [1, 0, 0], [0, 0, 1]], atol=1e-15)
    origin = np.array([0.5, 0.0, 0.0])
    step = BaseAdmittanceStep(BA, None, lookup=lambda fr: (rot, origin) if fr == "x" else None)
    assert step.on_wrench(0.0, (2.0, 0.0, 0.0), (0.0, 0.0, 0.0), "x") is None
    # f = (0, 2) in base_link acting at (0.5, 0): moment r × f = 0.5 * 2 = 1 N m
    assert step.ext.fresh(0.0) == pytest.approx((0.0, 2.0, 1.0))
    step.on_ee_pose((1.0, 0.0, 0.0), rd.ARM_BASE_LINK)  # no arm mount: ignored
    np.testing.assert_array_equal(step.point, BA.wrench_point_in_base_m)
    assert step.on_wrench(0.0, (1.0, 0.0, 0.0), (0.0, 0.0, 0.0), "") is None  # base_link
    assert step.ext.fresh(0.0) == pytest.approx((1.0, 0.0, 0.0))  # at the handle: r × f has no z
