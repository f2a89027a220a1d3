"""report.json of scripts/bringup keeps every key it had before the evaluation package
(taken from a report.json written by the code before the refactor), and a number under two
names is one number."""

from __future__ import annotations

import json

import pytest

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.reporting import RunTiming, run_report
from adaptive_guide.emulator.scenario import load_scenario
from adaptive_guide.evaluation.report import compute_report
from adaptive_guide.evaluation.trace import RunTrace

#: the keys of runs/20261215-022008-corridor_two_turns-s1-adaptive/report.json (before)
BEFORE_KEYS = (
    "scenario subject condition reached duration_s collisions min_clearance_m "
    "outside_footprint_pct mean_abs_py_m max_abs_py_m max_hand_force_n path_length_m "
    "human_path_length_m samples outside_footprint_walking_pct mean_hand_force_n "
    "p95_hand_force_n first_entry_s run_id outcome reason planner human_pose_source seed goal "
    "timeout_s real_time_factor achieved_real_time_factor wall_s startup_wall_s "
    "outside_footprint_after_entry_pct min_clearance_base_m min_clearance_arm_m "
    "min_clearance_person_m planner_status goals_reached tracking_error_mean_m "
    "tracking_error_max_m tracker_status patrol planner_text node_death message_counts "
    "resources bag commit"
).split()

EXTRAS = {
    "part_min_clearance_m": {"base": 0.21, "arm": 0.49, "person": 0.43},
    "planner_status": 3,
    "planner_text": "goal reached",
    "goals_reached": 0,
    "tracking_error": {"n": 4, "sum_m": 0.2, "max_m": 0.09, "max_at": {"t_s": 3.0}},
    "tracker_status": [(0.0, "searching"), (1.5, "tracking")],
    "message_counts": {"targets": 12},
}


def _walk() -> RunTrace:
    """The base drives 0 -> 4 m along x; the person 1.2 m behind on the path, then 0.6 m aside
    for the last 11 samples."""
    tr = RunTrace()
    for i in range(41):
        x = 0.1 * i
        y_h = 0.0 if i < 30 else 0.6
        tr.add(0.1 * i, (x, 0.0, 0.0), (x - 1.2, y_h), (x - 1.2, 0.0, 0.0), None, 20.0, 1.0)
    return tr


def _report(trace: RunTrace) -> dict:
    return run_report(
        BringupParams(),
        load_scenario("corridor_two_turns"),
        trace,
        EXTRAS,
        run_id="r",
        outcome="reached",
        reason="base and person in the goal region",
        goal=(4.0, 0.0, 0.0),
        timing=RunTiming(0.0, 2.0, 10.0, 8.0, 16.0),
        resources={"samples": 3},
        bag=None,
    )


def test_report_keeps_every_key_of_the_report_before():
    rep = _report(_walk())
    missing = [k for k in BEFORE_KEYS if k not in rep]
    assert missing == []
    json.dumps(rep, allow_nan=False)  # NaN / inf became null
    assert rep["achieved_real_time_factor"] == pytest.approx(1.0)  # 6 s sim in 6 s wall
    assert rep["startup_wall_s"] == 2.0 and rep["wall_s"] == 6.0
    assert rep["tracking_error_mean_m"] == pytest.approx(0.05)
    assert rep["tracking_error_max_at"] == {"t_s": 3.0}  # when the largest error was
    assert rep["tracker_status"]["counts"] == {"searching": 1, "tracking": 1}
    assert (rep["min_clearance_base_m"], rep["min_clearance_arm_m"]) == (0.21, 0.49)


def test_the_footprint_after_entry_is_the_walking_figure_under_its_bringup_name():
    rep = _report(_walk())
    # the first samples (person behind the start pose, x < -0.489) are outside: counted by
    # outside_footprint_pct, not by the entry-based figure; the last 11 (0.6 m aside) by both
    entry = next(i for i in range(41) if 0.1 * i - 1.2 >= -0.489 - 0.01)
    after = rep["outside_footprint_after_entry_pct"]
    assert after == rep["outside_footprint_walking_pct"]
    assert after == pytest.approx(100.0 * 11 / (41 - entry), abs=100.0 / (41 - entry))
    assert rep["outside_footprint_pct"] > after
    # the same numbers as the evaluation's own report of the trace
    plain = compute_report(
        _walk(), scenario="corridor_two_turns", subject=1, condition="adaptive", reached=True
    )
    assert {k: rep[k] for k in plain} == plain


def test_an_empty_run_has_every_key_and_nulls():
    rep = _report(RunTrace())
    assert [k for k in BEFORE_KEYS if k not in rep] == []
    assert rep["outside_footprint_after_entry_pct"] is None
    assert rep["outside_footprint_walking_pct"] is None and rep["samples"] == 0
