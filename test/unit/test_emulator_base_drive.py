"""Base driver (pure): limits, acceleration ramps, command timeout, bad commands."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.emulator.base_drive import BaseDrive
from adaptive_guide.emulator.config import BaseParams
from adaptive_guide.emulator.schedule import Schedule

DT = 0.001


def run(d: BaseDrive, t0: float, seconds: float, cmd=None) -> float:
    t = t0
    for _ in range(round(seconds / DT)):
        if cmd is not None:
            d.command(*cmd, t)
        d.step(t, DT)
        t += DT
    return t


def test_ramps_at_the_acceleration_limit_and_holds_the_command():
    p = BaseParams()
    d = BaseDrive(p)
    t = run(d, 0.0, 0.25, (0.5, 0.0, 0.0))
    assert d.vx == pytest.approx(p.max_linear_accel_mps2 * 0.25, abs=2e-3)
    run(d, t, 1.0, (0.5, 0.0, 0.0))
    assert d.vx == pytest.approx(0.5)
    assert d.x == pytest.approx(0.5 * 1.25 - 0.5 * 0.5**2 / p.max_linear_accel_mps2, abs=0.01)


def test_brakes_at_the_deceleration_limit_speeds_up_at_the_acceleration_limit():
    p = BaseParams()
    assert p.max_linear_decel_mps2 > p.max_linear_accel_mps2
    d = BaseDrive(p)
    t = run(d, 0.0, 1.0, (0.5, 0.0, 0.0))
    assert d.vx == pytest.approx(0.5)
    t = run(d, t, 0.1, (0.0, 0.0, 0.0))  # a commanded stop: braking
    assert d.vx == pytest.approx(0.5 - p.max_linear_decel_mps2 * 0.1, abs=2e-3)
    t = run(d, t, 0.1, (0.5, 0.0, 0.0))  # speeding up again: the acceleration limit
    assert d.vx == pytest.approx(0.3 + p.max_linear_accel_mps2 * 0.1, abs=2e-3)


def test_over_limit_is_clamped_and_nan_dropped_with_a_message():
    p = BaseParams()
    d = BaseDrive(p)
    assert "clamped" in d.command(3.0, 3.0, 0.0, 0.0)
    assert "clamped" in d.command(0.0, 0.0, -9.0, 0.0)
    assert d.command(0.2, 0.0, 0.1, 0.0) is None
    assert "NaN" in d.command(math.nan, 0.0, 0.0, 0.01)
    assert "NaN" in d.command(0.0, math.inf, 0.0, 0.01)
    assert d.rejected == 2 and d.clamped == 2
    d2 = BaseDrive(p)
    run(d2, 0.0, 3.0, (3.0, 3.0, 9.0))
    assert math.hypot(d2.vx, d2.vy) == pytest.approx(p.max_linear_speed_mps)
    assert d2.wz == pytest.approx(p.max_angular_speed_radps)


def test_command_timeout_decelerates_to_a_stop():
    p = BaseParams()
    d = BaseDrive(p)
    t = run(d, 0.0, 2.0, (0.8, 0.0, 0.5))
    assert d.vx == pytest.approx(0.8) and not d.timed_out
    t = run(d, t, p.cmd_timeout_s - 0.01)  # silence shorter than the timeout: keeps going
    assert d.vx == pytest.approx(0.8) and not d.timed_out
    t = run(d, t, 0.1)
    assert d.timed_out and d.vx < 0.8
    run(d, t, 0.8 / p.timeout_decel_mps2 + 0.05)
    assert d.vx == 0.0 and d.wz == 0.0


def test_pose_integrates_a_turning_twist():
    d = BaseDrive(BaseParams(max_angular_accel_radps2=20.0, max_linear_accel_mps2=10.0))
    run(d, 0.0, math.pi / 0.5, (0.5, 0.0, 0.5))  # half a circle of radius 1 m
    assert d.x == pytest.approx(0.0, abs=0.03)
    assert d.y == pytest.approx(2.0, abs=0.03)


def test_schedule_fires_each_output_at_its_rate():
    s = Schedule({"a": 100.0, "b": 25.0})
    counts = {"a": 0, "b": 0}
    for k in range(1000):
        for name in s.due(k * 0.001):
            counts[name] += 1
    assert counts == {"a": 100, "b": 25}
