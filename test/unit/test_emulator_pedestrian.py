"""Pedestrian (pure): walks its waypoints at its speed, back and forth when looping, legs;
pauses (wait_s); the oblivious walk unchanged by the social-pedestrian work (issue 11)."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.emulator import load_scenario
from adaptive_guide.emulator.pedestrian import BODY_RADIUS_M, Pedestrian, PedestrianState


def test_walks_the_path_at_its_speed_then_stops():
    ped = Pedestrian([(0, 0), (2, 0), (2, 2)], speed_mps=1.0, start_delay_s=1.0)
    assert ped.state(0.5)[:2] == (0.0, 0.0) and ped.state(0.5)[3] == 0.0
    x, y, h, v = ped.state(2.0)
    assert (x, y, v) == pytest.approx((1.0, 0.0, 1.0))
    x, y, h, v = ped.state(4.0)
    assert (x, y, h) == pytest.approx((2.0, 1.0, math.pi / 2))
    assert ped.state(10.0)[:2] == pytest.approx((2.0, 2.0)) and ped.state(10.0)[3] == 0.0


def test_loop_walks_back_and_legs_straddle_the_path():
    ped = Pedestrian([(0, -3), (0, 3)], speed_mps=1.0, loop=True, leg_separation_m=0.2)
    x, y, h, _ = ped.state(8.0)  # 6 m out, 2 m back
    assert (x, y) == pytest.approx((0.0, 1.0)) and h == pytest.approx(-math.pi / 2)
    (lx, ly), (rx, ry) = ped.legs(8.0)
    assert abs(lx - rx) == pytest.approx(0.2)  # lateral to the walking direction (y)
    assert abs(ly - ry) < 0.5  # within a step
    with pytest.raises(ValueError):
        Pedestrian([(0, 0)], 1.0)


#: (t [s], state(t), legs(t)) of crossing_pedestrian's pedestrian, computed by the Pedestrian of
#: main before the social pedestrians (1e84114's arithmetic)
BEFORE = [
    (0.0, (5.0, -3.0, 1.5707963267948966, 0.0), ((4.9, -3.0), (5.1, -3.0))),
    (2.0, (5.0, -3.0, 1.5707963267948966, 0.0), ((4.9, -3.0), (5.1, -3.0))),
    (3.3, (5.0, -1.57, 1.5707963267948966, 1.1),
     ((4.9, -1.4515470085796367), (5.1, -1.7353752956297805))),
    (4.7, (5.0, -0.02999999999999936, 1.5707963267948966, 1.1),
     ((4.9, -0.09398461544334559), (5.1, 0.06716495352466859))),
    (7.45, (5.0, 2.995000000000001, 1.5707963267948966, 1.1),
     ((4.9, 2.9072228214166547), (5.1, 3.0524213673973812))),
    (9.1, (5.0, 1.1899999999999995, -1.5707963267948966, 1.1),
     ((5.1, 1.059735042898183), (4.9, 1.367300749380539))),
    (13.0, (5.0, -2.8999999999999986, 1.5707963267948966, 1.1),
     ((4.9, -3.086047863489311), (5.1, -2.683954281247007))),
    (17.77, (5.0, 2.3470000000000013, 1.5707963267948966, 1.1),
     ((4.9, 2.138300695932149), (5.1, 2.518082905623998))),
    (30.01, (5.0, 2.1889999999999965, -1.5707963267948966, 1.1),
     ((5.1, 2.039311966444951), (4.9, 2.3832299361157476))),
]  # fmt: skip


def test_oblivious_unchanged_on_crossing_pedestrian():
    spec = load_scenario("crossing_pedestrian").pedestrians[0]
    assert spec.behaviour == "oblivious" and spec.wait_s == [] and spec.body_radius_m == 0.22
    ped = Pedestrian(
        [tuple(w) for w in spec.waypoints_m], spec.speed_mps, spec.loop, spec.start_delay_s,
        spec.leg_radius_m, spec.leg_separation_m,
    )  # fmt: skip
    for t, state, legs in BEFORE:
        assert ped.state(t) == pytest.approx(state, abs=1e-9, rel=0), t
        got = ped.legs(t)
        for leg, want in zip(got, legs, strict=True):
            assert leg == pytest.approx(want, abs=1e-9, rel=0), t
    # with all-zero pauses the pause schedule is not used at all: the same numbers
    zero = Pedestrian([(5.0, -3.0), (5.0, 3.0)], 1.1, True, 2.0, wait_s=[0.0, 0.0])
    for t, state, _ in BEFORE:
        assert zero.state(t) == state


def test_wait_s_stands_at_each_waypoint_on_arrival():
    ped = Pedestrian([(0, 0), (2, 0)], 1.0, loop=True, wait_s=[1.0, 0.5])
    assert ped.state(1.0) == pytest.approx((1.0, 0.0, 0.0, 1.0))
    for t in (2.0, 2.25, 2.49):  # at the far end 2.0-2.5 s
        x, y, _, v = ped.state(t)
        assert (x, y, v) == pytest.approx((2.0, 0.0, 0.0))
    assert ped.state(3.5) == pytest.approx((1.0, 0.0, -math.pi, 1.0))  # on the way back
    for t in (4.5, 5.0, 5.49):  # back at the start 4.5-5.5 s
        assert ped.state(t)[::3] == pytest.approx((0.0, 0.0))
    assert ped.state(6.1)[:2] == pytest.approx((0.6, 0.0))  # out again
    assert ped.state(11.6)[:2] == pytest.approx((0.6, 0.0))  # the cycle is 5.5 s
    (lx, ly), (rx, ry) = ped.legs(2.2)
    # standing: the legs side by side, across the path
    assert (lx, rx, abs(ly - ry)) == pytest.approx((2.0, 2.0, 0.2))
    once = Pedestrian([(0, 0), (1, 0), (1, 1)], 1.0, wait_s=[0, 2.0, 0])
    assert once.state(2.0)[:2] == (1.0, 0.0) and once.state(2.0)[3] == 0.0
    assert once.state(3.5)[:2] == pytest.approx((1.0, 0.5))
    assert once.state(9.0)[:2] == pytest.approx((1.0, 1.0)) and once.state(9.0)[3] == 0.0


def test_wait_s_needs_one_pause_per_waypoint():
    with pytest.raises(ValueError, match="wait_s: 1 pauses for 2 waypoints"):
        Pedestrian([(0, 0), (1, 0)], 1.0, wait_s=[1.0])
    with pytest.raises(ValueError, match="wait_s"):
        Pedestrian([(0, 0), (1, 0)], 1.0, wait_s=[1.0, -1.0])


def test_pedestrian_state_of_contract_3():
    ped = Pedestrian([(0, 0), (0, 4)], 0.8, name="pedestrian_2", leg_radius_m=0.05)
    st = ped.pedestrian_state(1.0)
    assert isinstance(st, PedestrianState)
    assert st.name == "pedestrian_2" and st.body_radius_m == BODY_RADIUS_M == 0.22
    assert (st.x, st.y, st.heading_rad) == pytest.approx((0.0, 0.8, math.pi / 2))
    assert (st.vx, st.vy) == pytest.approx((0.0, 0.8), abs=1e-12)
    assert st.legs == ped.legs(1.0) and st.leg_radius_m == 0.05
