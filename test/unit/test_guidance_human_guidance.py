"""Algorithm 1 (Sec. II-G): target selection, X_EE_des at D2, the y shift, X_H_des at D3."""

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.human_guidance import (
    HumanGuidance,
    HumanGuidanceParams,
    TargetSelector,
    load_targets_file,
)
from adaptive_guide.params import load_yaml

CONFIG = Path(__file__).resolve().parents[2] / "config" / "human_guidance.yaml"
P = HumanGuidanceParams()


def drive_straight(g: HumanGuidance, length_m: float, step_m: float = 0.01, y_shift=0.0):
    out = None
    for i in range(round(length_m / step_m) + 1):
        out = g.update(Pose2D(i * step_m, 0.0, 0.0), y_shift)
    return out


def test_first_target_at_least_d1_away():
    sel = TargetSelector(1.0, 2.0)
    sel.set_targets([Pose2D(0.1 * i, 0.0, 0.0) for i in range(30)])
    t = sel.select(Pose2D(0.0, 0.0, 0.0))
    assert t.x == pytest.approx(1.0)
    # near the end of the path nothing is D1 away: the last target (the goal)
    assert sel.select(Pose2D(2.5, 0.0, 0.0)).x == pytest.approx(2.9)


def test_predefined_trajectory_never_selects_passed_targets():
    # an out-and-back path: targets behind the base are D1 away again after 1 m
    xs = [0.1 * i for i in range(41)] + [4.0 - 0.1 * i for i in range(1, 41)]
    sel = TargetSelector(1.0, 2.0)
    sel.set_targets([Pose2D(x, 0.0, 0.0) for x in xs])
    picked = [sel.select(Pose2D(0.1 * i, 0.0, 0.0)).x for i in range(0, 25)]
    assert all(b >= a - 1e-9 for a, b in itertools.pairwise(picked))
    assert picked[-1] == pytest.approx(3.4)


def test_no_targets_holds_the_base_pose():
    g = HumanGuidance(P)
    base = Pose2D(1.0, 2.0, 0.3)
    assert g.update(base, 0.0).base_target == base


def test_startup_history_shorter_than_d2_and_d3():
    g = HumanGuidance(P)
    out = g.update(Pose2D(0.0, 0.0, 0.0), 0.0)
    # X_EE_des D2 straight behind the base, at hand height; X_H_des D3 behind that
    assert (out.ee_des.x, out.ee_des.y) == pytest.approx((-P.ee_distance_d2_m, 0.0))
    assert out.ee_z_m == P.hand_height_m
    assert out.human_des.x == pytest.approx(-P.ee_distance_d2_m - P.human_distance_d3_m)
    assert out.human_z_m == P.laser_height_m


def test_after_driving_the_poses_lie_on_the_driven_path():
    g = HumanGuidance(P)
    out = drive_straight(g, 2.0)
    assert out.ee_des.x == pytest.approx(2.0 - 0.80, abs=1e-9)
    assert out.human_des.x == pytest.approx(2.0 - 0.80 - 0.40, abs=1e-9)
    assert out.ee_des.yaw == pytest.approx(0.0) and out.human_des.yaw == pytest.approx(0.0)


def test_turn_poses_follow_the_base_path_not_the_base_heading():
    g = HumanGuidance(P)
    drive_straight(g, 2.0)
    # turn 90 deg left and drive 2 m along +y, base heading kept at 0 (omni base)
    out = None
    for i in range(1, 201):
        out = g.update(Pose2D(2.0, 0.01 * i, 0.0), 0.0)
    assert (out.ee_des.x, out.ee_des.y) == pytest.approx((2.0, 2.0 - 0.8), abs=1e-9)
    assert out.ee_des.yaw == pytest.approx(math.pi / 2)  # x along the motion
    assert out.human_des.yaw == pytest.approx(math.pi / 2)


def test_shift_moves_the_equilibrium_to_the_left_of_the_motion_for_positive_y():
    g = HumanGuidance(P)
    out = drive_straight(g, 2.0, y_shift=0.2)
    assert (out.ee_des_hat.x, out.ee_des_hat.y) == pytest.approx((1.2, 0.2), abs=1e-9)
    # X_H_des comes from the unshifted history: no feedback of the shift
    assert out.human_des.y == pytest.approx(0.0, abs=1e-12)
    # the shift is bounded by max_y_shift_m
    assert g.update(Pose2D(2.0, 0.0, 0.0), 5.0).y_shift_m == P.max_y_shift_m
    assert g.update(Pose2D(2.0, 0.0, 0.0), float("nan")).y_shift_m == 0.0


def test_equilibrium_orientation_is_the_default_handle_yawed_by_the_motion():
    g = HumanGuidance(P)
    out = g.update(Pose2D(0.0, 0.0, 0.0), 0.0)
    assert out.ee_quaternion_xyzw == pytest.approx(P.handle_quaternion_in_base_xyzw)
    g = HumanGuidance(P)
    q = g.update(Pose2D(0.0, 0.0, math.pi / 2), 0.0).ee_quaternion_xyzw
    # a yaw of +90 deg about the world z, composed on the left
    want = Rotation.from_euler("z", math.pi / 2) * Rotation.from_quat(
        P.handle_quaternion_in_base_xyzw
    )
    assert np.allclose(Rotation.from_quat(q).as_matrix(), want.as_matrix(), atol=1e-9)


def test_nan_base_pose_gives_no_output():
    assert HumanGuidance(P).update(Pose2D(float("nan"), 0.0, 0.0), 0.0) is None


def test_defaults_match_the_robot_in_its_default_posture():
    """D2, hand height and the handle orientation come from the URDF's default posture."""
    impedance = pytest.importorskip("adaptive_guide.impedance")
    c = impedance.CartesianImpedanceController(rd.urdf_xml(), rd.ARM_BASE_LINK, rd.EE_LINK)
    pos, quat = c.forward_kinematics(rd.DEFAULT_ARM_POSTURE)
    # arm_link0 at (-0.20, 0, 0.581) in base_link, yawed by pi
    ee_base = np.array([-0.20 - pos[0], -pos[1], 0.581 + pos[2]])
    assert math.hypot(ee_base[0], ee_base[1]) == pytest.approx(P.ee_distance_d2_m, abs=0.01)
    assert ee_base[2] == pytest.approx(P.hand_height_m, abs=0.01)
    q = Rotation.from_euler("z", math.pi) * Rotation.from_quat(quat)
    assert np.allclose(
        q.as_matrix(), Rotation.from_quat(P.handle_quaternion_in_base_xyzw).as_matrix(), atol=1e-3
    )


def test_config_file_loads_and_matches_the_defaults():
    assert load_yaml(HumanGuidanceParams, CONFIG) == P


def test_targets_file_csv_and_yaml(tmp_path):
    f = tmp_path / "t.csv"
    f.write_text("# x_m, y_m\n0, 0\n1, 0\n1, 1 # corner\n")
    t = load_targets_file(f)
    assert [(p.x, p.y) for p in t] == [(0, 0), (1, 0), (1, 1)]
    assert [p.yaw for p in t] == pytest.approx([0.0, math.pi / 2, math.pi / 2])
    y = tmp_path / "t.yaml"
    y.write_text("targets: [[0, 0, 0.1], [2, 0, 0.2]]\n")
    assert load_targets_file(y)[1] == Pose2D(2.0, 0.0, 0.2)
    (tmp_path / "bad.csv").write_text("1\n")
    with pytest.raises(ValueError):
        load_targets_file(tmp_path / "bad.csv")


def test_sparse_corner_list_never_goes_back_to_the_start():
    sel = TargetSelector(1.0, 2.0)
    sel.set_targets([Pose2D(0.0, 0.0, 0.0), Pose2D(8.0, 0.0, 0.0), Pose2D(8.0, 6.0, 0.0)])
    for x in (0.0, 1.0, 1.5, 4.0):  # (0, 0) is D1 away from x = 1 on: it must not come back
        assert sel.select(Pose2D(x, 0.0, 0.0)) == Pose2D(8.0, 0.0, 0.0)
    assert sel.select(Pose2D(8.0, 0.5, 0.0)) == Pose2D(8.0, 6.0, 0.0)


def test_densify_keeps_corners_and_bounds_spacing():
    from adaptive_guide.guidance.human_guidance import densify

    t = densify([Pose2D(0.0, 0.0, 0.0), Pose2D(1.0, 0.0, 0.0), Pose2D(1.0, 0.25, 0.0)], 0.1)
    assert len(t) == 11 + 3
    assert Pose2D(1.0, 0.0, 0.0) in t and t[-1] == Pose2D(1.0, 0.25, 0.0)
    gaps = [math.hypot(b.x - a.x, b.y - a.y) for a, b in itertools.pairwise(t)]
    assert max(gaps) <= 0.1 + 1e-12
    assert t[12].yaw == pytest.approx(math.pi / 2)  # inserted on the second segment


def test_history_longer_than_d2_but_not_yet_d2_plus_d3():
    g = HumanGuidance(P)
    out = drive_straight(g, 0.5)  # base history 0.5 m < D2: extrapolated; then found in D3
    assert out.ee_des.x == pytest.approx(0.5 - 0.8, abs=1e-9)
    assert out.human_des.x == pytest.approx(0.5 - 0.8 - 0.4, abs=1e-9)
    for i in range(51, 101):  # on to 1.0 m > D2: the crossing on the driven path
        out = g.update(Pose2D(0.01 * i, 0.0, 0.0), 0.0)
    assert out.ee_des.x == pytest.approx(0.2, abs=1e-9)
    assert out.human_des.x == pytest.approx(-0.2, abs=1e-9)
