"""Unit tests of the bringup's ROS-free parts: config, run folder, planning, reporting, plots.

The clearance model and the judge are adaptive_guide.evaluation's (test_evaluation_*.py)."""

from __future__ import annotations

import datetime as dt
import json
import math

import numpy as np
import pytest

from adaptive_guide.bringup.config import CONFIG_PATH, BringupParams
from adaptive_guide.bringup.planning import densify, goal_of, patrol_goals, plan_nodes
from adaptive_guide.bringup.reporting import finite_or_none, format_summary
from adaptive_guide.bringup.run_folder import RunFolder, make_run_id
from adaptive_guide.emulator.scenario import Scenario, load_scenario
from adaptive_guide.evaluation.report import compute_report
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.params import ParamError, load_yaml


def test_config_file_loads_strictly_and_rejects_bad_values():
    cfg = load_yaml(BringupParams, CONFIG_PATH, strict=True)
    assert cfg.condition == "adaptive" and cfg.real_time_factor == 1.0
    assert "/odom" in cfg.bag_topics and "/ground_truth/human_pose" in cfg.bag_topics
    with pytest.raises(ValueError, match="condition"):
        BringupParams(condition="fast")
    with pytest.raises(ValueError, match="human_pose_source"):
        BringupParams(human_pose_source="camera")


def test_config_error_names_the_key(tmp_path):
    p = tmp_path / "b.yaml"
    p.write_text("timeout_s: -3\n")
    with pytest.raises(ParamError, match="timeout_s"):
        load_yaml(BringupParams, p, strict=False)


def test_run_id_and_folder_layout(tmp_path):
    rid = make_run_id(
        "config/scenarios/open lab.yaml", 3, "baseline", dt.datetime(2026, 1, 2, 3, 4, 5)
    )
    assert rid == "20260102-030405-open_lab-s3-baseline"
    f = RunFolder.create(None, tmp_path / "r", rid)
    assert f.logs.is_dir() and f.ros_logs.is_dir() and f.params.is_dir()
    assert f.report.name == "report.json" and f.bag.parent == f.root
    (f.root / "x").write_text("1")
    with pytest.raises(FileExistsError):
        RunFolder.create(None, tmp_path / "r", rid)


def test_densify_and_goal_of_predefined_trajectory():
    pts = densify([[0.0, 0.0], [1.0, 0.0], [1.0, 0.5]], spacing_m=0.25)
    assert pts[0] == [0.0, 0.0] and pts[-1] == [1.0, 0.5]
    assert len(pts) == 4 + 2 + 1
    steps = np.linalg.norm(np.diff(np.asarray(pts), axis=0), axis=1)
    assert steps.max() <= 0.25 + 1e-12
    s = load_scenario("corridor_two_turns")
    assert goal_of(s, None) == (14.0, 6.0, 0.0)
    assert goal_of(s, [(0.0, 0.0, 0.0), (3.0, 4.0, 1.0)]) == (3.0, 4.0, 1.0)


def test_report_json_has_the_interface_keys_and_no_nan(tmp_path):
    tr = RunTrace()
    for i in range(20):
        x = 0.1 * i
        tr.add(
            i * 0.05, (x, 0.0, 0.0), (x - 1.2, 0.05), (x - 1.2, 0.0, 0.0), (x - 0.8, 0.0), 10.0, 0.5
        )
    rep = compute_report(tr, scenario="s", subject=1, condition="adaptive", reached=True)
    rep.update(
        run_id="r",
        outcome="reached",
        reason="ok",
        planner="reference",
        achieved_real_time_factor=float("nan"),
        wall_s=None,
        min_clearance_base_m=math.inf,
    )
    clean = finite_or_none(rep)
    text = json.dumps(clean, allow_nan=False)
    back = json.loads(text)
    for k in (
        "scenario",
        "subject",
        "condition",
        "reached",
        "duration_s",
        "collisions",
        "min_clearance_m",
        "outside_footprint_pct",
        "mean_abs_py_m",
        "max_abs_py_m",
        "max_hand_force_n",
        "path_length_m",
    ):
        assert k in back
    assert back["mean_abs_py_m"] == pytest.approx(0.05)
    assert back["min_clearance_base_m"] is None
    f = RunFolder.create(None, tmp_path / "x", "x")
    summary = format_summary(back, f)
    assert summary.splitlines()[-1] == str(f.root)
    assert "reached        True" in summary


def test_patrol_goals_loop_the_reference_path():
    s = Scenario(name="sq", reference_path_m=[[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]])
    g = patrol_goals(s)
    assert [(x, y) for x, y, _ in g] == [(6.0, 0.0), (6.0, 6.0), (0.0, 6.0), (0.0, 0.0)]
    # each goal's yaw points at the next one (north, west, south, east)
    assert [round(yaw / (math.pi / 2)) for *_, yaw in g] == [1, 2, -1, 0]
    with pytest.raises(ValueError, match="reference_path_m"):
        patrol_goals(Scenario(name="none"))


def test_plots_write_pngs_with_gaps_in_the_trace(tmp_path):
    from adaptive_guide.bringup import plots

    tr = RunTrace()
    for i in range(50):
        x = 0.1 * i
        lost = 20 <= i < 25  # the person untracked for a while: None entries
        tr.add(
            0.05 * i, (x, 0.0, 0.0), None if lost else (x - 1.2, 0.05), (x - 1.2, 0.0, 0.0),
            (x - 0.8, 0.02), 12.0, 0.8, None if lost else (0.05, -0.02),
            None if lost else 40.0, None if lost else 0.9,
        )  # fmt: skip
    tr.targets = [(0.5 * k, 0.0) for k in range(12)]
    s = load_scenario("corridor_two_turns")
    xy = plots.plot_xy(tr, s, tmp_path / "xy.png", {"all_targets": tr.targets})
    ts = plots.plot_timeseries(tr, tmp_path / "ts.png")
    for f in (xy, ts):
        data = f.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


def test_plan_nodes_with_the_planner_and_with_a_predefined_trajectory(tmp_path):
    s = load_scenario("corridor_two_turns")
    cfg = BringupParams(condition="baseline", subject_id=4, seed=7)
    specs, targets = plan_nodes(cfg, tmp_path / "scn.yaml", s, tmp_path)
    names = [n.name for n in specs]
    assert names == [
        "legs_tracker", "map_publisher", "obstacle_avoidance", "human_guidance",
        "adaptive_pulling", "virtual_torques", "base_admittance", "speech", "speech_cues",
        "map_odom", "robot_state_publisher",
        "emulator",
    ]  # fmt: skip
    p = {n.name: n.params for n in specs}
    assert targets is None and p["human_guidance"]["targets_file"] == ""
    assert p["adaptive_pulling"]["mode"] == "baseline"
    assert p["map_publisher"]["map_file"].endswith("maps/corridor_two_turns.yaml")
    assert (p["emulator"]["subject_id"], p["emulator"]["seed"]) == (4, 7)
    assert p["emulator"]["scenario"] == str(tmp_path / "scn.yaml")
    # robot_state_publisher publishes the links (ee_link under arm_link8): not the emulator
    assert p["emulator"]["publish_robot_tf"] is False
    assert p["robot_state_publisher"]["publish_frequency"] == 50.0  # = /joint_states' rate
    assert p["speech"]["output_dir"] == str(tmp_path)  # WAVs + speech.jsonl in the run
    # the reference trajectory, Σ_H from the ground truth: no tracker, no planner, no map
    cfg = BringupParams(planner="reference", human_pose_source="ground_truth")
    specs, targets = plan_nodes(cfg, tmp_path / "scn.yaml", s, tmp_path)
    names = [n.name for n in specs]
    assert names == [
        "human_guidance",
        "adaptive_pulling",
        "virtual_torques",
        "base_admittance",
        "speech",
        "speech_cues",
        "map_odom",
        "robot_state_publisher",
        "emulator",
    ]
    assert specs[-2].executable.endswith("/robot_state_publisher")
    hg = specs[0].params
    assert hg["targets_file"] == str(tmp_path / "targets.csv")
    assert targets[0][:2] == pytest.approx(s.reference_path_m[0])
    assert targets[-1][:2] == pytest.approx(s.reference_path_m[-1])
    assert goal_of(s, targets)[:2] == pytest.approx(s.reference_path_m[-1])
    with pytest.raises(FileNotFoundError, match="no targets file"):
        plan_nodes(BringupParams(planner=str(tmp_path / "nope.csv")), tmp_path, s, tmp_path)


def test_report_and_summary_show_contacts_by_part_people_clearance_and_holds(tmp_path):
    """run_report takes the monitor's contact summary and status texts (its snapshot) through
    compute_report; the summary prints them."""
    from adaptive_guide.bringup.reporting import RunTiming, run_report
    from adaptive_guide.evaluation.clearance import Clearances
    from adaptive_guide.evaluation.contacts import ContactLog

    log = ContactLog()
    for k in range(40):  # base still 2 s, then a walking pedestrian 3 cm into its side
        t = 100.0 + 0.05 * k
        pairs = {("base", "pedestrian_0"): 0.5 if k < 40 - 10 else -0.03, ("arm", "wall_2"): 0.4}
        log.add(t, Clearances(0.5, 0.4, 1.0, pairs, pairs["base", "pedestrian_0"]), 0.0, 0.0,
                {"pedestrian_0": 1.1})  # fmt: skip
    tr = RunTrace()
    for k in range(40):
        tr.add(100.0 + 0.05 * k, (0.0, 0.0, 0.0), (-1.2, 0.0), None, None, 5.0, 0.4)
    extras = {
        "contacts": log.summary(),
        "status_texts": [(100.0, ""), (100.5, "hold: yielding to person 0"), (101.2, "ok")],
        "goal_sent_s": 100.0,
    }
    rep = run_report(
        BringupParams(), load_scenario("crossing_pedestrian"), tr, extras, run_id="r",
        outcome="reached", reason="ok", goal=(10.0, 0.0, 0.0),
        timing=RunTiming(0.0, 1.0, 100.0, 3.0, 101.95),
    )  # fmt: skip
    assert rep["contacts_by_part"] == {"base": 1, "arm": 0, "person": 0}
    assert rep["contacts"][0]["start_s"] == pytest.approx(101.5)
    assert (rep["contacts_unavoidable"], rep["contacts_avoidable"]) == (1, 0)
    assert rep["people_min_clearance_m"] == pytest.approx(-0.03)
    assert rep["holds"] == 1 and rep["hold_time_s"] == pytest.approx(0.7)
    summary = format_summary(rep, RunFolder.create(None, tmp_path / "s", "s"))
    assert (
        "contacts       1: base 1, arm 0, person 0 (1 unavoidable, 0 avoidable): "
        "base-pedestrian_0" in summary
    )
    assert "people         min clearance -0.03 m, holds 1 (0.7 s)" in summary
