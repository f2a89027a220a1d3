"""Issue 12, the force bound's configuration: config/cartesian_impedance_controller.yaml ->
ImpedanceControllerParams.max_force_n -> the C++ controller (make_controller)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide import robot_description as rd
from adaptive_guide.impedance_config import ImpedanceControllerParams, make_controller
from adaptive_guide.params import ParamError, from_mapping, load_yaml

YAML = rd.PACKAGE_ROOT / "config" / "cartesian_impedance_controller.yaml"
#: ISO/TS 15066, Annex A: quasi-static contact on the hand
ISO_HAND_N = 140.0


def test_the_config_bounds_the_force_below_the_iso_hand_limit():
    p = load_yaml(ImpedanceControllerParams, YAML)
    assert p.max_force_n == ImpedanceControllerParams().max_force_n == 120.0
    assert p.max_force_n < ISO_HAND_N
    c = make_controller(p)
    assert c.max_force == 120.0


@pytest.mark.parametrize("bad", [0.0, -10.0, 150.0, math.nan, math.inf])
def test_a_bound_out_of_range_stops_at_load_naming_the_key(bad):
    with pytest.raises(ParamError, match="max_force_n"):
        from_mapping(ImpedanceControllerParams, {"max_force_n": bad}, strict=False)


def test_make_controller_saturates_at_the_configured_bound():
    c = make_controller(ImpedanceControllerParams(max_force_n=50.0, filter_gain=1.0))
    c.set_max_desired_speed(0.0)
    q = rd.DEFAULT_ARM_POSTURE
    p, quat = c.forward_kinematics(q)
    c.set_equilibrium(np.asarray(p) + [0.2, 0.0, 0.0], quat)  # k_x 1000 N/m: 200 N unbounded
    c.update(q, np.zeros(7), 1e-3)
    f = np.asarray(c.cartesian_force())[:3]
    assert np.linalg.norm(f) == pytest.approx(50.0)
    assert f[0] == pytest.approx(50.0, rel=1e-9)  # along the error: direction kept
    assert c.saturated_count == 1
