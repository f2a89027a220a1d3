"""Batch planning, statistics, experiment.json and report.md of the experiments (no sim)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from adaptive_guide.experiments.batch import (
    PAPER,
    by_condition,
    finite_or_none,
    plan_trials,
    sign_test,
    summarize,
)
from adaptive_guide.experiments.compare import compare_reports
from adaptive_guide.experiments.report import write_report


def fake_report(subject, condition, py, out, order=0):
    return {
        "scenario": "open_lab", "subject": subject, "condition": condition, "reached": True,
        "duration_s": 30.0 + subject, "collisions": 0, "min_clearance_m": 1.0,
        "outside_footprint_pct": out + 5.0, "outside_footprint_walking_pct": out,
        "mean_abs_py_m": py, "max_abs_py_m": 3 * py, "max_hand_force_n": 40.0, "order": order,
    }  # fmt: skip


def test_trials_are_every_subject_by_condition_in_a_seeded_random_order():
    a = plan_trials(range(1, 13), ["adaptive", "baseline"], order_seed=7)
    b = plan_trials(range(1, 13), ["adaptive", "baseline"], order_seed=7)
    c = plan_trials(range(1, 13), ["adaptive", "baseline"], order_seed=8)
    key = [(s.subject, s.condition) for s in a]
    assert key == [(s.subject, s.condition) for s in b] != [(s.subject, s.condition) for s in c]
    assert sorted(key) == sorted((s, k) for s in range(1, 13) for k in ("adaptive", "baseline"))
    assert key != sorted(key)  # shuffled
    assert [s.order for s in a] == list(range(1, 25))
    # a subject walks with the same seed in both conditions (paired comparison)
    seeds = {}
    for s in a:
        seeds.setdefault(s.subject, set()).add(s.seed)
    assert all(len(v) == 1 for v in seeds.values())
    assert a[0].name.startswith("01-s")


def test_sign_test_twelve_of_twelve_is_below_one_in_a_thousand():
    st = sign_test(np.full(12, 0.01), np.full(12, 0.05))
    assert st["adaptive_lower"] == 12 and st["n"] == 12
    assert st["p"] == pytest.approx(2 * 0.5**12)  # 0.000488 < 0.001 as the paper's
    assert st["p"] < 0.001


def test_sign_test_drops_ties_and_is_symmetric():
    a = np.array([1.0, 1.0, 2.0, 3.0, 0.5])
    b = np.array([1.0, 2.0, 1.0, 4.0, 1.0])
    st = sign_test(a, b)
    assert st["ties"] == 1 and st["n"] == 4 and st["adaptive_lower"] == 3
    assert st["p"] == pytest.approx(0.625)
    assert sign_test(b, a)["p"] == pytest.approx(st["p"])
    assert sign_test(np.ones(3), np.ones(3))["p"] is None


def test_by_condition_means_and_medians():
    reps = [fake_report(s, "adaptive", 0.01 * s, 0.0) for s in (1, 2, 3)]
    reps += [fake_report(s, "baseline", 0.1 * s, 10.0 * s) for s in (1, 2, 3)]
    bc = by_condition(reps)
    assert bc["adaptive"]["mean_abs_py_m"]["mean"] == pytest.approx(0.02)
    assert bc["baseline"]["outside_footprint_walking_pct"]["median"] == pytest.approx(20.0)
    assert bc["baseline"]["n"] == 3 and bc["baseline"]["reached"] == 3


def test_experiment_json_has_the_interface_keys_and_the_report_the_paper_values(tmp_path):
    reps = [fake_report(s, "adaptive", 0.01, 0.0) for s in range(1, 13)]
    reps += [fake_report(s, "baseline", 0.05 + 0.001 * s, 8.0) for s in range(1, 13)]
    reps[0]["min_clearance_m"] = math.nan  # NaN must not break the JSON
    exp = summarize(reps, {"jobs": 2, "wall_time_s": 100.0, "drift_scale": 1.0})
    text = json.dumps(finite_or_none(exp))
    back = json.loads(text)
    for k in ("trials", "by_condition", "sign_test_p", "paper"):
        assert k in back
    assert back["paper"]["outside_footprint_pct"] == {"adaptive": 0.0, "baseline": 22.84}
    assert back["sign_test_p"] < 0.001
    assert set(back["by_condition"]) == {"adaptive", "baseline"}
    sweep = [
        {"drift_scale": s, "sign_test_p": 0.001, "adaptive_outside_footprint_walking_pct": 0.0,
         "baseline_outside_footprint_walking_pct": 4.0 * s, "adaptive_mean_abs_py_m": 0.01,
         "baseline_mean_abs_py_m": 0.03 * s}
        for s in (0.5, 1.0, 2.0)
    ]  # fmt: skip
    md = write_report(tmp_path, back, sweep, None, poc_left="planner not ready").read_text()
    assert "22.84" in md and "p = " in md and "| 2 |" in md
    assert "less often than the paper's 22.84 %" in md  # 8 % baseline: the difference is stated
    assert "Not run: planner not ready" in md
    assert PAPER["sign_test_p_max"] == 0.001


def test_lane_comparison_flags_figures_outside_their_tolerance():
    a = fake_report(1, "adaptive", 0.020, 1.0)
    a["departure_duration_s"] = 30.0
    b = dict(a, mean_abs_py_m=0.024, departure_duration_s=31.5)
    assert all(c.ok for c in compare_reports(a, b))
    bad = {c.figure: c.ok for c in compare_reports(a, dict(b, mean_abs_py_m=0.08, collisions=1))}
    assert bad["mean_abs_py_m"] is False and bad["collisions"] is False
    assert bad["departure_duration_s"] is True
    from adaptive_guide.experiments.compare import departure_duration_s

    t = [0.0, 1.0, 2.0, 3.0, 4.0]
    assert departure_duration_s(t, [(0, 0), (0.05, 0), (0.1, 0), (0.5, 0), (1, 0)]) == 2.0
