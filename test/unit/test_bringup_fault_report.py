"""report.json of a run with fault events: ``events`` (merged start/end records, times since
the goal) and ``stalls`` (still > 30 s sim outside the faults), and the summary lines."""

from __future__ import annotations

import json

import pytest

from adaptive_guide.bringup.config import CONFIG_PATH, BringupParams
from adaptive_guide.bringup.reporting import RunTiming, format_summary, run_report
from adaptive_guide.bringup.run_folder import RunFolder
from adaptive_guide.emulator.scenario import load_scenario
from adaptive_guide.evaluation.fault_events import FaultEventLog
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.params import load_yaml


def _trace(goal_s: float) -> RunTrace:
    """10 s at 0.5 m/s, then 50 s still (a stop that outlasts its fault), at 20 Hz."""
    tr = RunTrace()
    x = 0.0
    for i in range(1201):
        t = goal_s + 0.05 * i
        x += 0.5 * 0.05 if t - goal_s < 10.0 else 0.0
        tr.add(t, (x, 0.0, 0.0), (x - 1.2, 0.0), None, None, 5.0, 0.5)
    return tr


def _report(events: list[dict], tmp_path):
    cfg = load_yaml(BringupParams, CONFIG_PATH)
    goal_s = 2.0
    log = FaultEventLog()
    for rec in events:
        log.add(rec)
    extras = {"events": log.events(goal_s), "goal_sent_s": goal_s}
    rep = run_report(cfg, load_scenario("faults_corridor"), _trace(goal_s), extras, run_id="r",
                     outcome="timeout", reason="t", goal=(14.0, 6.0, 0.0),
                     timing=RunTiming(0.0))  # fmt: skip
    return json.loads(json.dumps(rep, allow_nan=False)), RunFolder.create(None, tmp_path, "x")


def test_a_stop_outlasting_its_fault_is_a_stall_counted_from_the_clear(tmp_path):
    start = {"index": 2, "kind": "e_stop", "phase": "start", "t_s": 12.0, "travelled_m": 5.0,
             "duration_s": 5.0}  # fmt: skip
    rep, folder = _report([start, {**start, "phase": "end", "t_s": 17.0}], tmp_path)
    (ev,) = rep["events"]
    assert ev["kind"] == "e_stop" and ev["t_s"] == 12.0 and ev["end_s"] == 17.0
    assert ev["after_goal_s"] == pytest.approx(10.0) and ev["duration_s"] == 5.0
    assert rep["goal_sent_sim_s"] == 2.0
    st = rep["stalls"]
    # still from 12 s (goal + 10 s) to the end (62 s); the e-stop covers 12..17 s
    assert st["count"] == 1
    assert st["intervals"][0][0] == pytest.approx(17.0, abs=0.06)
    assert st["intervals"][0][1] == pytest.approx(62.0, abs=1e-6)
    summary = format_summary(rep, folder)
    assert "fault events   1: e_stop@12.0s" in summary and "stalls         1" in summary


def test_a_fault_still_active_at_the_end_leaves_no_stall(tmp_path):
    let_go = {"index": 3, "kind": "let_go", "phase": "start", "t_s": 12.0, "travelled_m": 5.0,
              "keep_walking": False}  # fmt: skip
    rep, _ = _report([let_go], tmp_path)
    assert rep["events"][0]["end_s"] is None and rep["events"][0]["keep_walking"] is False
    assert rep["stalls"]["count"] == 0 and rep["stalls"]["intervals"] == []


def test_no_events_no_fault_lines_but_stalls_still_counted(tmp_path):
    rep, folder = _report([], tmp_path)
    assert rep["events"] == []
    assert rep["stalls"]["count"] == 1  # 12..62 s still, nothing active: the freeze of issue 12
    assert "stalls         1" in format_summary(rep, folder)


def test_safety_stops_from_the_state_changes():
    from adaptive_guide.evaluation.safety_log import safety_stops

    changes = [
        (0.0, "stop: no odom yet; no tracker status"),
        (1.5, "ok"),
        (10.0, "stop: scan_front silent"),
        (10.6, "ok"),
        (20.0, "slow: hand force over 120 N"),
        (21.0, "stop: grip released; slow: hand force over 120 N"),
        (23.0, "estop"),
    ]
    got = safety_stops(changes, t_from_s=2.0)  # the start-up's stop ended before the goal
    assert got == [
        {"reason": "stop: scan_front silent", "start_s": 10.0, "end_s": 10.6},
        {"reason": "slow: hand force over 120 N", "start_s": 20.0, "end_s": 21.0},
        {"reason": "stop: grip released; slow: hand force over 120 N", "start_s": 21.0,
         "end_s": 23.0},
        {"reason": "estop", "start_s": 23.0, "end_s": None},  # still on at the end
    ]  # fmt: skip
    # a stop on at the goal starts there
    assert safety_stops(changes, t_from_s=1.0)[0] == {
        "reason": "stop: no odom yet; no tracker status", "start_s": 1.0, "end_s": 1.5}  # fmt: skip
    assert safety_stops([]) == []


def test_safety_stops_in_the_report_and_the_summary(tmp_path):
    cfg = load_yaml(BringupParams, CONFIG_PATH)
    extras = {"goal_sent_s": 2.0, "safety_state": [(0.0, "stop: no odom yet"), (1.0, "ok"),
                                                   (12.0, "estop"), (14.5, "ok")]}  # fmt: skip
    rep = run_report(cfg, load_scenario("faults_corridor"), _trace(2.0), extras, run_id="r",
                     outcome="timeout", reason="t", goal=(14.0, 6.0, 0.0),
                     timing=RunTiming(0.0))  # fmt: skip
    assert rep["safety_stops"] == [{"reason": "estop", "start_s": 12.0, "end_s": 14.5}]
    assert rep["safety_supervisor"] is False
    assert "safety stops   1: estop@12.0s" in format_summary(
        rep, RunFolder.create(None, tmp_path, "x")
    )


def test_plan_nodes_with_the_safety_supervisor(tmp_path):
    from adaptive_guide.bringup.planning import node_yaml, plan_nodes

    s = load_scenario("faults_corridor")
    specs, _ = plan_nodes(BringupParams(safety_supervisor=True), tmp_path / "s.yaml", s, tmp_path)
    p = {n.name: n.params for n in specs}
    assert [n.name for n in specs].index("safety_supervisor") < len(specs) - 1  # before the clock
    assert p["virtual_torques"]["require_alpha_limit"] is True
    assert p["safety_supervisor"] == node_yaml("safety_supervisor")  # the full graph: as is
    assert p["map_publisher"]["map_file"].endswith("maps/faults_corridor.yaml")
    # a predefined trajectory and the ground truth: no targets source, no tracker checks
    cfg = BringupParams(safety_supervisor=True, planner="reference",
                        human_pose_source="ground_truth")  # fmt: skip
    specs, _ = plan_nodes(cfg, tmp_path / "s.yaml", s, tmp_path)
    ss = {n.name: n.params for n in specs}["safety_supervisor"]
    names = [src["name"] for src in ss["sources"]]
    assert "targets" not in names and "odom" in names and len(names) == 9
    assert ss["tracker_lost"]["policy"] == ss["tracker_coasting"]["policy"] == "off"
    assert ss["tracker_lost"]["off_s"] == node_yaml("safety_supervisor")["tracker_lost"]["off_s"]
    # the node loads what it gets strictly (every key, validated)
    from adaptive_guide.params import from_mapping
    from adaptive_guide.safety.params import SafetySupervisorParams

    prm = from_mapping(SafetySupervisorParams, ss, "/safety_supervisor", strict=True)
    assert prm.tracker_lost.policy == "off"
    # without the supervisor: virtual_torques as configured (no limit required)
    specs, _ = plan_nodes(BringupParams(), tmp_path / "s.yaml", s, tmp_path)
    p = {n.name: n.params for n in specs}
    assert "safety_supervisor" not in p and p["virtual_torques"]["require_alpha_limit"] is False
