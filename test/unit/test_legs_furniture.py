"""Issue 12 item 3: never lock on furniture. Table legs and boxes at leg height beside the
path (0.5-1.5 m from the person's line), the person behind the handle, the base driving and
turning 90 deg; the person is hidden 0.6 s four times (someone passes between, a bag swings),
the moments when a tracker grabs the nearest leg-like thing. Also the two rejection rules on
their own (rejection.py)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.legs.rejection import GaitCheck, StaticMap
from adaptive_guide.legs.synthetic import (
    REAR_LASER,
    LaserModel,
    Scene,
    box,
    cast,
    guided_walk,
    table,
    track_walk,
)
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
OLD = dataclasses.replace(P, handle_reach_m=0.0)  # before issue 12, without odometry


def drive(t: float) -> tuple[float, float]:
    """1 s still, 0.5 m/s along +x to x = 4 m, a 90 deg left turn in place, then along +y."""
    if t < 1.0:
        return 0.0, 0.0
    if 9.0 <= t < 9.0 + math.pi / 2:
        return 0.0, 1.0
    return 0.5, 0.0


FRAMES = guided_walk(drive, 20.0, 0.02, response_s=1.0, speed_mps=1.0)


def clutter(off_m: float) -> Scene:
    """Tables (legs r = 2.5 cm) and boxes (0.3-0.4 m) beside both legs of the path, their
    near side off_m from the person's line (odom)."""
    sc = Scene()
    sc.circles += table(0.2, off_m + 0.3, 0.9, 0.6) + table(1.6, -off_m - 0.45, 0.9, 0.9)
    sc.segments += box(0.9, -off_m - 0.15, 0.3) + box(2.1, off_m + 0.2, 0.4)
    sc.circles += table(3.9 - off_m - 0.3, 3.0, 0.6, 0.9)
    sc.segments += box(3.9 + off_m + 0.15, 2.4, 0.3) + box(3.9 + off_m + 0.2, 3.6, 0.4)
    return sc


def hidden(t: float) -> bool:
    return any(a <= t < a + 0.6 for a in (5.5, 8.0, 12.0, 14.0))


def pieces(sc: Scene) -> list[np.ndarray]:
    """Each table leg and each box side's middle (odom)."""
    legs = [np.array(c[:2]) for c in sc.circles]
    return legs + [np.array([(a + c) / 2, (b + d) / 2]) for a, b, c, d in sc.segments]


def on_furniture(params, off_m: float, use_odom: bool):
    """(scans whose pose is on a piece of furniture, switches onto it, statuses, errors)."""
    sc = clutter(off_m)
    tr = LegsTracker(params, info=lambda m: None)
    res = track_walk(tr, FRAMES, scene_extra=sc, every=2, use_odom=use_odom, hidden=hidden)
    things = pieces(sc)
    on, switches, prev, errs = 0, 0, False, []
    for o, fr in zip(res.outputs, res.frames, strict=True):
        if o.person_xy is None:
            prev = False
            continue
        est = np.array(fr.base.transform_point(*o.person_xy))
        d_person = float(np.hypot(*(est - fr.person_xy)))
        d_thing = min(float(np.hypot(*(est - q))) for q in things)
        now = d_thing < d_person and d_person > 0.3
        on += now
        switches += now and not prev
        prev = now
        errs.append(d_person)
    return on, switches, [o.status for o in res.outputs], np.array(errs)


@pytest.mark.parametrize("off_m", [0.4, 0.55, 0.8, 1.2])
def test_clutter_beside_the_path_is_never_the_person(off_m):
    sc = clutter(off_m)
    d_min = min(min(np.hypot(*(f.person_xy - q)) for q in pieces(sc)) for f in FRAMES)
    assert d_min > 0.3  # beside the path, never in the person's way
    on, switches, st, e = on_furniture(P, off_m, use_odom=True)
    assert (on, switches) == (0, 0)
    assert Status.LOST not in st
    # the errors include the predicted poses while the person is hidden
    assert e.mean() < 0.02 and e.max() < 0.2


def test_clutter_the_old_tracker_switches_to_furniture():
    """The bug of issue 12 (68 tracking/coasting switches, locked 2.26 m from the person):
    without odometry and the static map, the same walk switches onto furniture and is lost.
    (With the stale-offset one-leg rule it stayed on furniture for 106 scans, up to 2.15 m
    off; the one-leg Sigma_H of _one_leg_centre halves the drift: 22 scans, 0.43 m, still
    one switch and 68 scans lost: the static map is what keeps it off furniture.)"""
    on, switches, st, e = on_furniture(OLD, 0.4, use_odom=False)
    assert switches >= 1 and on > 10
    assert st.count(Status.LOST) > 20
    assert e.max() > 0.3


# ---------------------------------------------------------------- the rules on their own
def test_static_map_marks_what_stays_while_the_base_moves():
    sm = StaticMap(window_s=1.5, cell_m=0.08, base_motion_m=0.3, memory_s=30.0)
    table_leg = np.array([[2.0, 1.0]])
    for k in range(60):  # 25 Hz, 2.4 s, the base at 0.5 m/s along x
        t = 0.04 * k
        walker = np.array([[0.5 * t - 1.3, 0.0]])  # moves with the base
        st = sm.update(t, np.array([0.5 * t, 0.0]), np.vstack((table_leg, walker)), "rear")
        if t < 1.3:  # judged once the window is 90 % full (1.35 s)
            assert not st.any()
    assert st.tolist() == [True, False]
    # remembered: the base stops, the leg is still furniture, a new point beside it is not
    for k in range(60, 100):
        st = sm.update(0.04 * k, np.array([1.2, 0.0]), np.array([[2.03, 1.0], [2.5, 1.0]]), "rear")
    assert st.tolist() == [True, False]


def test_static_map_does_not_judge_a_standing_base():
    sm = StaticMap(window_s=1.5, cell_m=0.08, base_motion_m=0.3, memory_s=30.0)
    for k in range(100):  # a person standing behind a standing base: never furniture
        st = sm.update(0.04 * k, np.zeros(2), np.array([[-1.3, 0.1], [-1.3, -0.1]]), "rear")
        assert not st.any()


def test_gait_check_lets_a_moving_pair_without_gait_go():
    g = GaitCheck(window_s=2.0, min_travel_m=0.4, min_leg_motion_m=0.06, min_samples=10)
    walker = GaitCheck(window_s=2.0, min_travel_m=0.4, min_leg_motion_m=0.06, min_samples=10)
    cart, person = [], []
    for k in range(100):
        t = 0.04 * k
        c = np.array([0.5 * t, 0.0])
        cart.append(g.no_gait(t, c, np.array([0.0, 0.3])))  # rigid
        swing = 0.2 * math.sin(2 * math.pi * t)  # legs swing +-0.2 m along the heading
        person.append(walker.no_gait(t, c, np.array([2 * swing, 0.2])))
    # judged once the window is 90 % full (1.8 s: scan 45)
    assert not any(cart[:45]) and all(cart[45:])
    assert not any(person)


def test_a_cart_near_the_handle_is_let_go_for_lack_of_gait():
    """The guided person is away; a two-wheeled cart (rigid pair, 0.3 m apart) rolls past the
    handle at 0.5 m/s: it may be locked (it moves, so it is not furniture), but it is let go
    within gait_window_s plus a few scans, and never published after."""
    tr = LegsTracker(P, info=lambda m: None)
    laser = LaserModel()
    base = Pose2D(0.0, 0.0, 0.0)
    outs = []
    for k in range(150):
        t = 0.04 * k
        scene = Scene()
        y = -1.5 + 0.5 * t
        scene.circles += [(-1.2, y, 0.06), (-1.5, y, 0.06)]
        r = cast(scene, REAR_LASER, laser)
        outs.append(tr.process_scan(t, r, laser.angle_min_rad, laser.angle_increment_rad,
                                    laser.range_min_m, laser.range_max_m, REAR_LASER,
                                    base_in_odom=base))  # fmt: skip
    tracked = [k for k, o in enumerate(outs) if o.person_xy is not None]
    assert tracked  # it was locked (a moving pair near the handle)
    runs = np.split(np.array(tracked), np.flatnonzero(np.diff(tracked) > 1) + 1)
    assert max(len(r) for r in runs) * 0.04 <= P.gait_window_s + 0.3
    assert outs[-1].person_xy is None
