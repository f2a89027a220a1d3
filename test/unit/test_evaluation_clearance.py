"""The clearance and contact model (adaptive_guide.evaluation.clearance, .polygons), with the
arm mount of the URDF (robot_description.ARM_BASE_IN_BASE)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.emulator.scenario import Box, Scenario, Wall, load_scenario
from adaptive_guide.evaluation.clearance import ClearanceModel, ee_in_odom
from adaptive_guide.evaluation.polygons import (
    point_polygon_signed,
    polygon_distance,
    rectangle,
    segment_polygon_distance,
)


def test_polygon_distances():
    a = rectangle(0.0, 0.0, 0.0, 2.0, 2.0)  # [-1, 1]^2
    b = rectangle(3.0, 0.0, 0.0, 2.0, 2.0)  # [2, 4] x [-1, 1]
    assert polygon_distance(a, b) == pytest.approx(1.0)
    c = rectangle(1.5, 0.0, 0.0, 2.0, 2.0)  # overlaps a by 0.5 along x
    assert polygon_distance(a, c) == pytest.approx(-0.5)
    # a square rotated by 45 deg: its corner at sqrt(2) from its centre
    d = rectangle(1.0 + math.sqrt(2.0) + 0.3, 0.0, math.pi / 4, 2.0, 2.0)
    assert polygon_distance(a, d) == pytest.approx(0.3, abs=1e-9)
    assert point_polygon_signed(np.array([0.0, 0.5]), a) == pytest.approx(-0.5)
    assert point_polygon_signed(np.array([0.0, 3.0]), a) == pytest.approx(2.0)
    # a segment crossing the square without an end inside it
    assert segment_polygon_distance(np.array([-3.0, 0.0]), np.array([3.0, 0.0]), a) == 0.0
    assert segment_polygon_distance(
        np.array([-3.0, 2.0]), np.array([3.0, 2.0]), a
    ) == pytest.approx(1.0)


def _corridor() -> Scenario:
    # corridor 2.4 m wide (walls 0.1 m thick, centred on y = +-1.2), one box at x = 3
    return Scenario(
        name="t",
        walls=[
            Wall(x0_m=-5.0, y0_m=-1.2, x1_m=10.0, y1_m=-1.2),
            Wall(x0_m=-5.0, y0_m=1.2, x1_m=10.0, y1_m=1.2),
        ],
        boxes=[Box(x_m=3.0, y_m=0.9, size_x_m=0.5, size_y_m=0.4)],
    )


def test_clearance_of_base_arm_and_person_in_a_corridor():
    m = ClearanceModel(_corridor(), person_radius_m=0.2, arm_radius_m=0.05)
    # base centred: half width 0.3075 -> 1.2 - 0.05 - 0.3075 to the walls
    c = m.evaluate((0.0, 0.0, 0.0), ee_xy=(-0.8, 0.0), person_xy=(-1.2, 0.0))
    assert c.base_m == pytest.approx(1.15 - 0.3075, abs=1e-9)
    assert c.arm_m == pytest.approx(1.15 - 0.05, abs=1e-9)
    assert c.person_m == pytest.approx(1.15 - 0.2, abs=1e-9)
    # the person's disk into the south wall: contact
    c = m.evaluate((0.0, 0.0, 0.0), person_xy=(-1.2, -1.0))
    assert c.person_m < 0.0 and c.min_m == c.person_m
    assert math.isinf(c.arm_m)
    # base front at x = 2.489, box's west face at 2.75 (the north wall is 0.3925 away)
    c = m.evaluate((2.0, 0.45, 0.0))
    assert c.base_m == pytest.approx(2.75 - (2.0 + 0.489), abs=1e-9)


def test_pedestrians_are_the_bodies_given_each_a_disc_of_its_radius():
    s = load_scenario("crossing_pedestrian")
    m = ClearanceModel(s)
    # without pedestrians (none given: the model does not walk them from the spec and the
    # time) the nearest obstacle is the south wall (face at y = -3.95)
    alone = m.evaluate((5.0, -2.5, 0.0))
    assert alone.base_m == pytest.approx(3.95 - (2.5 + 0.3075), abs=1e-9)
    assert math.isinf(alone.people_m)
    # the pedestrian standing at its start (5, -3): its body disc (0.22 m), not its legs,
    # 0.5 - 0.3075 - 0.22 = -0.0275 m into the base's side
    (ped,) = m.pedestrian_bodies([(5.0, -3.0)])
    c = m.evaluate((5.0, -2.5, 0.0), pedestrians=[ped])
    assert ped.body_radius_m == s.pedestrians[0].body_radius_m == 0.22
    assert c.base_m == pytest.approx(0.5 - 0.3075 - 0.22, abs=1e-9)
    assert c.pairs["base", "pedestrian_0"] == c.base_m == c.people_m
    # the wall, 1.14 m away, is measured when it is the nearest, not when the pedestrian is
    assert alone.pairs["base", "wall_0"] == alone.base_m
    assert ("base", "wall_0") not in c.pairs


def test_walls_a_lower_bound_rules_out_are_not_measured_and_nothing_else_changes():
    """Every part's smallest distance equals the one over all walls and boxes, and every pair
    within MAP_MEASURED_WITHIN_M (all a contact log can see) is in ``pairs`` with its exact
    value, on random poses in a walled scenario with boxes."""
    from adaptive_guide.evaluation.clearance import ARM_BASE_IN_BASE, MAP_MEASURED_WITHIN_M
    from adaptive_guide.evaluation.polygons import (
        point_polygon_signed,
        polygon_distance,
        rectangle,
        segment_polygon_distance,
    )
    from adaptive_guide.geometry import Pose2D

    s = load_scenario("corridor_two_turns")
    m = ClearanceModel(s)
    assert m.named_polygons
    rng = np.random.default_rng(3)
    xs = [q[:, 0] for _n, q in m.named_polygons]
    ys = [q[:, 1] for _n, q in m.named_polygons]
    lo = (min(map(np.min, xs)), min(map(np.min, ys)))
    hi = (max(map(np.max, xs)), max(map(np.max, ys)))
    measured = skipped = 0
    for _ in range(300):
        base = (*rng.uniform(lo, hi), float(rng.uniform(-np.pi, np.pi)))
        ee = tuple(rng.uniform(lo, hi))
        h = np.array(rng.uniform(lo, hi))
        c = m.evaluate(base, ee, h)
        pose = Pose2D(*base)
        foot = rectangle(base[0], base[1], base[2], *m.base_size)
        a = np.array(pose.transform_point(ARM_BASE_IN_BASE.x, ARM_BASE_IN_BASE.y))
        full = {}
        for name, q in m.named_polygons:
            full["base", name] = polygon_distance(foot, q)
            full["arm", name] = segment_polygon_distance(a, np.array(ee), q) - m.arm_radius_m
            full["person", name] = point_polygon_signed(h, q) - m.person_radius_m
        for part, got in (("base", c.base_m), ("arm", c.arm_m), ("person", c.person_m)):
            assert got == min(d for (pt, _n), d in full.items() if pt == part)
        for key, d in full.items():
            if d <= MAP_MEASURED_WITHIN_M:
                assert c.pairs[key] == d, key
            if key in c.pairs:
                assert c.pairs[key] == d
                measured += 1
            else:
                skipped += 1
    assert skipped > measured  # most walls are ruled out by the bound


def test_ee_in_odom_matches_the_arm_mount():
    # arm_link0 at (-0.2, 0) yawed by pi: an ee 0.6 m along arm x is 0.8 m behind base_link
    assert ee_in_odom((0.0, 0.0, 0.0), (0.6, 0.0)) == pytest.approx((-0.8, 0.0))
    x, y = ee_in_odom((1.0, 2.0, math.pi / 2), (0.6, 0.1))
    assert (x, y) == pytest.approx((1.0 + 0.1, 2.0 - 0.8))


def test_the_arm_starts_at_the_urdf_arm_mount():
    from adaptive_guide import robot_description as rd

    # ee_link at arm_link0's origin: the arm mount itself (urdf arm_mount_joint, x = -0.20)
    assert ee_in_odom((0.0, 0.0, 0.0), (0.0, 0.0)) == pytest.approx(
        (rd.ARM_MOUNT_X_M, rd.ARM_MOUNT_Y_M), abs=1e-12
    )
    # a capsule from the mount to a handle 0.6 m further back, a wall 0.5 m behind the mount
    s = Scenario(name="w", walls=[Wall(x0_m=-0.7, y0_m=-3.0, x1_m=-0.7, y1_m=3.0)])
    m = ClearanceModel(s, arm_radius_m=0.0)
    c = m.evaluate((0.0, 0.0, 0.0), ee_xy=(rd.ARM_MOUNT_X_M - 0.3, 0.0))
    assert c.arm_m == pytest.approx(0.7 - 0.05 - (0.3 - rd.ARM_MOUNT_X_M), abs=1e-9)


def test_rectangle_corners_turn_with_the_yaw():
    r = rectangle(1.0, 2.0, math.pi / 2, 2.0, 1.0)
    # counter-clockwise from (+x, +y) of the rectangle's frame: its x is odom's y
    assert r == pytest.approx(np.array([[0.5, 3.0], [0.5, 1.0], [1.5, 1.0], [1.5, 3.0]]))


def test_the_clearance_defaults_are_the_bringup_config_values():
    import yaml

    from adaptive_guide.bringup.config import CONFIG_PATH, BringupParams
    from adaptive_guide.evaluation import clearance

    cfg = yaml.safe_load(CONFIG_PATH.read_text())
    m = ClearanceModel(Scenario(name="empty"))
    assert m.person_radius_m == clearance.PERSON_RADIUS_M == cfg["person_radius_m"]
    assert m.arm_radius_m == clearance.ARM_RADIUS_M == cfg["arm_radius_m"]
    assert BringupParams().person_radius_m == cfg["person_radius_m"]
    assert BringupParams().arm_radius_m == cfg["arm_radius_m"]
