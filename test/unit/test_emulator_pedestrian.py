"""Pedestrian (pure): walks its waypoints at its speed, back and forth when looping, legs."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.emulator.pedestrian import Pedestrian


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
