"""Virtual torques shaping (Sec. II-H, eqs. 18-24), F_des = 80 N."""

import math
from dataclasses import replace
from pathlib import Path

import pytest

from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.virtual_torques import (
    VirtualTorquesParams,
    direction_vector,
    target_in_base,
    virtual_torques,
)
from adaptive_guide.params import load_yaml

CONFIG = Path(__file__).resolve().parents[2] / "config" / "virtual_torques.yaml"
P = VirtualTorquesParams()
PAPER = replace(P, slowdown_radius_m=0.0, arrival_radius_m=0.0)  # eqs. 18-24 only


def test_target_ahead_full_force_no_turn():
    assert virtual_torques(2.0, 0.0, 1.0, P) == pytest.approx((80.0, 0.0, 0.0))
    assert virtual_torques(2.0, 0.0, 0.25, P) == pytest.approx((20.0, 0.0, 0.0))


def test_eqs_18_to_24_for_a_diagonal_target():
    n, wx, wy, wth = direction_vector(3.0, 4.0)
    assert (n, wx, wy) == pytest.approx((5.0, 0.6, 0.8))
    assert wth == pytest.approx(math.atan2(0.8, 0.6))
    f = virtual_torques(3.0, 4.0, 0.5, PAPER)
    assert f == pytest.approx((0.6 * 80 * 0.5, 0.8 * 80 * 0.5, wth * 40.0 * 0.5))


def test_target_on_the_left_turns_the_base_left():
    """REP-105: +y is left and +μ_z counter-clockwise: the base turns toward the target."""
    _, fy, mz = virtual_torques(0.0, 1.5, 1.0, P)
    assert fy == pytest.approx(80.0) and mz == pytest.approx(math.pi / 2 * 40.0)
    assert virtual_torques(0.0, -1.5, 1.0, P)[2] == pytest.approx(-math.pi / 2 * 40.0)


def test_zero_length_target_vector_gives_zero_not_nan():
    assert direction_vector(0.0, 0.0) == (0.0, 0.0, 0.0, 0.0)
    assert virtual_torques(0.0, 0.0, 1.0, PAPER) == (0.0, 0.0, 0.0)
    assert virtual_torques(float("nan"), 0.0, 1.0, P) == (0.0, 0.0, 0.0)
    assert virtual_torques(1.0, 0.0, float("nan"), P) == (0.0, 0.0, 0.0)


def test_alpha_is_clamped_and_zero_stops():
    assert virtual_torques(2.0, 0.0, 0.0, P) == (0.0, 0.0, 0.0)
    assert virtual_torques(2.0, 0.0, 3.0, P) == pytest.approx((80.0, 0.0, 0.0))


def test_slowdown_and_arrival_near_the_goal():
    assert virtual_torques(0.25, 0.0, 1.0, P)[0] == pytest.approx(80.0 * 0.25 / 0.5)
    assert virtual_torques(0.04, 0.0, 1.0, P) == (0.0, 0.0, 0.0)
    assert virtual_torques(0.25, 0.0, 1.0, PAPER)[0] == pytest.approx(80.0)


def test_target_in_base_frame():
    base = Pose2D(1.0, 1.0, math.pi / 2)  # facing +y in odom
    assert target_in_base(base, Pose2D(1.0, 3.0, 0.0)) == pytest.approx((2.0, 0.0))
    assert target_in_base(base, Pose2D(0.0, 1.0, 0.0)) == pytest.approx((0.0, 1.0))


def test_config_file():
    assert load_yaml(VirtualTorquesParams, CONFIG) == P
