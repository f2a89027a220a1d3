"""Run metrics (adaptive_guide.evaluation): swept footprint, lateral deviation, contact events."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.evaluation.deviation import lateral_deviation, normalized_py_profile
from adaptive_guide.evaluation.footprint import outside_footprint_pct
from adaptive_guide.evaluation.report import compute_report, count_events
from adaptive_guide.evaluation.trace import RunTrace, trace_from_arrays, trace_to_arrays


def straight_base(n=200, length=4.0):
    x = np.linspace(0.0, length, n)
    return np.c_[x, np.zeros(n), np.zeros(n)]


def test_person_on_the_swept_footprint_is_inside():
    base = straight_base()
    human = np.c_[np.linspace(-0.4, 3.5, 50), np.full(50, 0.25)]  # within the 0.615 m width
    assert outside_footprint_pct(base, human) == 0.0


def test_person_beside_the_footprint_is_outside():
    base = straight_base()
    human = np.c_[np.linspace(0.0, 3.0, 40), np.r_[np.full(10, 0.5), np.full(30, 0.0)]]
    assert outside_footprint_pct(base, human) == pytest.approx(25.0)


def test_turning_base_sweeps_its_rotated_rectangle():
    yaw = np.linspace(0, math.pi / 2, 100)
    base = np.c_[np.zeros(100), np.zeros(100), yaw]
    # (0, 0.45) is outside the unrotated rectangle's width but inside the rotated length
    assert outside_footprint_pct(base, np.array([[0.0, 0.45]])) == 0.0
    assert outside_footprint_pct(base, np.array([[0.6, 0.6]])) == 100.0


def test_lateral_deviation_in_the_desired_frame():
    # desired pose heading +y: a person at +x of it is to its right, y = -1
    assert lateral_deviation((1.0, 0.0), (0.0, 0.0, math.pi / 2)) == pytest.approx(-1.0)
    assert lateral_deviation((0.0, 2.0), (0.0, 0.0, 0.0)) == pytest.approx(2.0)


def test_contacts_count_as_events():
    assert count_events(np.array([0, 1, 1, 0, 1, 0, 0, 1], bool)) == 3
    assert count_events(np.array([], bool)) == 0


def test_report_keys_and_values():
    tr = RunTrace()
    for i in range(101):
        x = 0.02 * i
        tr.add(
            0.1 * i,
            (x, 0.0, 0.0),
            (x - 1.2, 0.1),
            (x - 1.2, 0.0, 0.0),
            (x - 0.8, 0.0),
            5.0 + i % 3,
            0.5,
        )
    r = compute_report(tr, scenario="s", subject=1, condition="adaptive", reached=True)
    for key in (
        "scenario", "subject", "condition", "reached", "duration_s", "collisions",
        "min_clearance_m", "outside_footprint_pct", "mean_abs_py_m", "max_abs_py_m",
        "max_hand_force_n",
    ):  # fmt: skip
        assert key in r
    assert r["mean_abs_py_m"] == pytest.approx(0.1)
    assert r["max_hand_force_n"] == 7.0
    assert r["mean_hand_force_n"] == pytest.approx(np.mean([5.0 + i % 3 for i in range(101)]))
    assert r["p95_hand_force_n"] == 7.0
    assert r["duration_s"] == pytest.approx(10.0)
    assert r["collisions"] == 0 and r["min_clearance_m"] == 0.5
    prof = normalized_py_profile(tr, bins=10)
    assert len(prof) == 10 and all(v == pytest.approx(0.1) for v in prof)


def test_walking_footprint_counts_from_the_first_entry():
    base = straight_base()
    # 10 samples behind the start (outside), then 30 on the path (inside), 10 beside (outside)
    human = np.r_[
        np.c_[np.linspace(-1.5, -1.0, 10), np.zeros(10)],
        np.c_[np.linspace(0.0, 3.0, 30), np.zeros(30)],
        np.c_[np.linspace(3.0, 3.5, 10), np.full(10, 0.6)],
    ]
    assert outside_footprint_pct(base, human) == pytest.approx(40.0)
    assert outside_footprint_pct(base, human, from_first_entry=True) == pytest.approx(25.0)
    # a person who never enters it is outside all the time, either way
    far = np.c_[np.linspace(0.0, 3.0, 20), np.full(20, 2.0)]
    assert outside_footprint_pct(base, far, from_first_entry=True) == 100.0


def test_report_has_the_walking_figures_and_the_trace_round_trips():
    tr = RunTrace()
    for i in range(101):
        x = 0.02 * i
        tr.add(0.1 * i, (x, 0.0, 0.0), (x - 1.2, 0.0), (x - 1.2, 0.0, 0.0), None, 1.0, 0.5)
    tr.targets = [(0.0, 0.0), (2.0, 0.0)]
    r = compute_report(tr, scenario="s", subject=1, condition="baseline", reached=True)
    # the person is behind the start until x - 1.2 >= -0.489 (half the base length)
    assert r["outside_footprint_pct"] > r["outside_footprint_walking_pct"] == 0.0
    assert r["first_entry_s"] == pytest.approx(3.6, abs=0.15)
    back = trace_from_arrays(trace_to_arrays(tr))
    assert back.base == tr.base and back.human == tr.human and back.ee_desired == tr.ee_desired
    assert back.targets == tr.targets and back.p_sat == tr.p_sat
    r2 = compute_report(back, scenario="s", subject=1, condition="baseline", reached=True)
    assert r2 == r


def test_peak_and_p95_hand_force():
    """Issue 12: peak_hand_force_n (the same number as max_hand_force_n) and p95_hand_force_n
    of a synthetic walk: 0..99 N once each, shuffled, and one 150 N spike."""
    forces = [float(v) for v in np.random.default_rng(5).permutation(100)]
    forces.insert(40, 150.0)
    tr = RunTrace()
    for i, f in enumerate(forces):
        x = 0.02 * i
        tr.add(0.02 * i, (x, 0.0, 0.0), (x - 1.2, 0.0), (x - 1.2, 0.0, 0.0), None, f, 1.0)
    r = compute_report(tr, scenario="s", subject=7, condition="adaptive", reached=True)
    assert r["peak_hand_force_n"] == 150.0
    assert r["max_hand_force_n"] == r["peak_hand_force_n"]
    # numpy's linear interpolation over the 101 sorted values: rank 95 is 95 N
    assert r["p95_hand_force_n"] == pytest.approx(95.0)
    assert r["p95_hand_force_n"] < 140.0 < r["peak_hand_force_n"]
    empty = compute_report(RunTrace(), scenario="s", subject=1, condition="a", reached=False)
    assert empty["peak_hand_force_n"] == 0.0 and empty["p95_hand_force_n"] == 0.0
