"""The safety supervisor's building blocks: hysteresis, the limit's ramp, the params."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.params import ParamError, from_mapping, load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT
from adaptive_guide.safety import AlphaLimitRamp, Hysteresis, Level, SafetySupervisorParams


def test_hysteresis_trips_after_on_s_and_releases_after_off_s():
    h = Hysteresis(on_s=0.2, off_s=0.5)
    assert not h.update(0.0, True)
    assert not h.update(0.19, True)
    assert h.update(0.2, True)  # held 0.2 s
    assert h.update(0.3, False)
    assert h.update(0.79, False)
    assert not h.update(0.8, False)  # gone 0.5 s


def test_hysteresis_restarts_when_the_condition_flickers_or_time_runs_back():
    h = Hysteresis(on_s=0.2, off_s=0.5)
    h.update(0.0, True)
    h.update(0.15, False)  # flicker: the wait restarts
    assert not h.update(0.3, True)
    assert not h.update(0.45, True)
    assert h.update(0.5, True)  # 0.2 s since 0.3
    h2 = Hysteresis(on_s=0.2, off_s=0.5)
    h2.update(10.0, True)
    assert not h2.update(0.0, True)  # sim restart: no trip from the jump
    assert h2.update(0.2, True)


def test_hysteresis_with_zero_delay_follows_at_once():
    h = Hysteresis(0.0, 0.0)
    assert h.update(0.0, True) and not h.update(0.0, False)


def test_ramp_is_rate_bounded_both_ways_and_starts_at_zero():
    r = AlphaLimitRamp(down_per_s=10.0, up_per_s=0.5)
    assert r.update(0.0, 1.0) == 0.0  # start: the safe side
    assert r.update(1.0, 1.0) == pytest.approx(0.5)
    assert r.update(3.0, 1.0) == 1.0  # never past the target
    assert r.update(3.02, 0.0) == pytest.approx(0.8)  # 10 /s x 20 ms
    assert r.update(3.12, 0.0) == 0.0
    assert r.update(3.2, 0.3) == pytest.approx(0.04)
    assert r.update(3.0, 0.3) == pytest.approx(0.04)  # time ran back: held


def test_ramp_takes_non_finite_or_out_of_range_targets_as_the_safe_bound():
    r = AlphaLimitRamp(100.0, 100.0, initial=1.0)
    r.update(0.0, 1.0)
    assert r.update(1.0, math.nan) == 0.0
    assert r.update(2.0, 5.0) == 1.0
    assert r.update(3.0, -1.0) == 0.0


def test_levels_order_and_policies():
    assert Level.OK < Level.SLOW < Level.STOP < Level.ESTOP
    assert [Level.of_policy(p) for p in ("off", "slow", "stop")] == [0, 1, 2]


def test_the_yaml_loads_and_bad_values_name_their_key():
    p = load_yaml(SafetySupervisorParams, PACKAGE_ROOT / "config" / "safety_supervisor.yaml")
    names = [s.name for s in p.sources]
    for n in ("scan_front", "scan_rear", "odom", "human_pose", "ee_wrench", "targets"):
        assert n in names
    assert p.hand_force_limit_n <= 140.0  # ISO/TS 15066 quasi-static, hand
    with pytest.raises(ParamError, match="tracker_lost"):
        from_mapping(SafetySupervisorParams, {"tracker_lost": {"policy": "brake"}}, "/ss")
    with pytest.raises(ParamError, match="sources"):
        from_mapping(SafetySupervisorParams, {"sources": [{"name": "x", "topic": "/x",
                                                           "policy": "halt"}]}, "/ss")  # fmt: skip
    with pytest.raises(ParamError, match="hand_force_release_n"):
        from_mapping(
            SafetySupervisorParams, {"hand_force_limit_n": 100.0, "hand_force_release_n": 120.0}
        )


def test_the_yaml_nominal_handle_is_d2_behind_the_base():
    from adaptive_guide.robot_description import HANDLE_DISTANCE_M

    p = load_yaml(SafetySupervisorParams, PACKAGE_ROOT / "config" / "safety_supervisor.yaml")
    assert p.nominal_handle_in_base_m == [-HANDLE_DISTANCE_M, 0.0]
    assert SafetySupervisorParams().nominal_handle_in_base_m == [-HANDLE_DISTANCE_M, 0.0]
