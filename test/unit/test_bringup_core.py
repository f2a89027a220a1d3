"""Unit tests of the bringup's ROS-free parts: config, run folder, clearance, judge, plots."""

from __future__ import annotations

import datetime as dt
import json
import math

import numpy as np
import pytest

from adaptive_guide.bringup import judge
from adaptive_guide.bringup.clearance import (
    ClearanceModel,
    ee_in_odom,
    point_polygon_signed,
    polygon_distance,
    rectangle,
    segment_polygon_distance,
)
from adaptive_guide.bringup.config import CONFIG_PATH, BringupParams
from adaptive_guide.bringup.run_folder import RunFolder, make_run_id
from adaptive_guide.bringup.runner import densify, finite_or_none, format_summary, goal_of
from adaptive_guide.emulator.scenario import Box, Scenario, Wall, load_scenario
from adaptive_guide.metrics import RunTrace, compute_report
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


def test_polygon_distances():
    a = rectangle(0.0, 0.0, 0.0, 2.0, 2.0)  # [-1, 1]^2
    b = rectangle(3.0, 0.0, 0.0, 2.0, 2.0)  # [2, 4] x [-1, 1]
    assert polygon_distance(a, b) == pytest.approx(1.0)
    c = rectangle(1.5, 0.0, 0.0, 2.0, 2.0)  # overlaps a by 0.5 along x
    assert polygon_distance(a, c) == pytest.approx(-0.5)
    # a square rotated by 45 deg: its corner at sqrt(2) from its centre
    d = rectangle(1.0 + math.sqrt(2.0) + 0.3, 0.0, math.pi / 4, 2.0, 2.0)
    assert polygon_distance(a, d) == pytest.approx(0.3, abs=1e-9)
    assert point_polygon_signed(np.array([0.0, 0.5]), a) == pytest.approx(-0.5)
    assert point_polygon_signed(np.array([0.0, 3.0]), a) == pytest.approx(2.0)
    # a segment crossing the square without an end inside it
    assert segment_polygon_distance(np.array([-3.0, 0.0]), np.array([3.0, 0.0]), a) == 0.0
    assert segment_polygon_distance(
        np.array([-3.0, 2.0]), np.array([3.0, 2.0]), a
    ) == pytest.approx(1.0)


def _corridor() -> Scenario:
    # corridor 2.4 m wide (walls 0.1 m thick, centred on y = +-1.2), one box at x = 3
    return Scenario(
        name="t",
        walls=[
            Wall(x0_m=-5.0, y0_m=-1.2, x1_m=10.0, y1_m=-1.2),
            Wall(x0_m=-5.0, y0_m=1.2, x1_m=10.0, y1_m=1.2),
        ],
        boxes=[Box(x_m=3.0, y_m=0.9, size_x_m=0.5, size_y_m=0.4)],
    )


def test_clearance_of_base_arm_and_person_in_a_corridor():
    m = ClearanceModel(_corridor(), person_radius_m=0.2, arm_radius_m=0.05)
    # base centred: half width 0.3075 -> 1.2 - 0.05 - 0.3075 to the walls
    c = m.evaluate(0.0, (0.0, 0.0, 0.0), ee_xy=(-0.8, 0.0), person_xy=(-1.2, 0.0))
    assert c.base_m == pytest.approx(1.15 - 0.3075, abs=1e-9)
    assert c.arm_m == pytest.approx(1.15 - 0.05, abs=1e-9)
    assert c.person_m == pytest.approx(1.15 - 0.2, abs=1e-9)
    # the person's disk into the south wall: contact
    c = m.evaluate(0.0, (0.0, 0.0, 0.0), person_xy=(-1.2, -1.0))
    assert c.person_m < 0.0 and c.min_m == c.person_m
    assert math.isinf(c.arm_m)
    # base front at x = 2.489, box's west face at 2.75 (the north wall is 0.3925 away)
    c = m.evaluate(0.0, (2.0, 0.45, 0.0))
    assert c.base_m == pytest.approx(2.75 - (2.0 + 0.489), abs=1e-9)


def test_clearance_pedestrian_legs_move_with_time():
    s = load_scenario("crossing_pedestrian")
    m = ClearanceModel(s)
    # the pedestrian stands at (5, -3) until 2 s: its legs 0.19 m from the base's side
    early = m.evaluate(0.0, (5.0, -2.5, 0.0))
    assert early.base_m < 0.2
    # 3 m further north by then: the nearest obstacle is the south wall (face at y = -3.95)
    later = m.evaluate(2.0 + 3.0 / 1.1, (5.0, -2.5, 0.0))
    assert later.base_m == pytest.approx(3.95 - (2.5 + 0.3075), abs=1e-9)


def test_ee_in_odom_matches_the_arm_mount():
    # arm_link0 at (-0.2, 0) yawed by pi: an ee 0.6 m along arm x is 0.8 m behind base_link
    assert ee_in_odom((0.0, 0.0, 0.0), (0.6, 0.0)) == pytest.approx((-0.8, 0.0))
    x, y = ee_in_odom((1.0, 2.0, math.pi / 2), (0.6, 0.1))
    assert (x, y) == pytest.approx((1.0 + 0.1, 2.0 - 0.8))


def test_goal_region_needs_base_and_person():
    g = (10.0, 2.0)
    assert judge.in_goal_region((9.9, 2.0), (8.8, 2.0), g, 0.35, 1.6)
    assert not judge.in_goal_region((9.9, 2.0), (8.0, 2.0), g, 0.35, 1.6)  # person 2 m away
    assert not judge.in_goal_region((9.5, 2.0), (8.8, 2.0), g, 0.35, 1.6)  # base 0.5 m away
    assert not judge.in_goal_region((10.0, 2.0), None, g, 0.35, 1.6)


def test_stop_watch_finds_when_the_base_stopped_for_good():
    w = judge.StopWatch(t_death_s=10.0, threshold_mps=0.02)
    for t, v in [
        (9.9, 0.5),
        (10.0, 0.5),
        (10.5, 0.3),
        (11.0, 0.01),
        (11.2, 0.05),
        (11.5, 0.01),
        (12.0, 0.0),
    ]:
        w.add(t, v)
    assert w.stop_time_s() == pytest.approx(1.5)
    s = w.summary()
    assert s["base_stopped"] and s["speed_at_death_mps"] == 0.5 and s["watched_s"] == 2.0
    moving = judge.StopWatch(t_death_s=0.0, threshold_mps=0.02)
    moving.add(0.0, 0.4)
    moving.add(1.0, 0.3)
    assert moving.stop_time_s() is None and not moving.summary()["base_stopped"]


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
    from adaptive_guide.bringup.runner import patrol_goals

    s = Scenario(name="sq", reference_path_m=[[0.0, 0.0], [6.0, 0.0], [6.0, 6.0], [0.0, 6.0]])
    g = patrol_goals(s)
    assert [(x, y) for x, y, _ in g] == [(6.0, 0.0), (6.0, 6.0), (0.0, 6.0), (0.0, 0.0)]
    # each goal's yaw points at the next one (north, west, south, east)
    assert [round(yaw / (math.pi / 2)) for *_, yaw in g] == [1, 2, -1, 0]
    with pytest.raises(ValueError, match="reference_path_m"):
        patrol_goals(Scenario(name="none"))


def test_outside_footprint_after_entry_leaves_out_the_approach():
    from adaptive_guide.bringup.runner import outside_footprint_after_entry_pct

    tr = RunTrace()
    # base drives 0 -> 4 m along x; the person 1.2 m behind, on the path, then 0.6 m aside
    for i in range(41):
        x = 0.1 * i
        y_h = 0.0 if i < 30 else 0.6
        tr.add(0.1 * i, (x, 0.0, 0.0), (x - 1.2, y_h), None, None, 0.0, 1.0)
    full = compute_report(tr, scenario="s", subject=1, condition="adaptive", reached=True)
    # the first samples (person behind the start pose, x < -0.49) are outside: counted by
    # compute_report, not by the entry-based figure; the last 11 (0.6 m aside) by both
    after = outside_footprint_after_entry_pct(tr)
    assert full["outside_footprint_pct"] > after
    entry = next(i for i in range(41) if 0.1 * i - 1.2 >= -0.49 - 0.01)
    assert after == pytest.approx(100.0 * 11 / (41 - entry), abs=100.0 / (41 - entry))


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
