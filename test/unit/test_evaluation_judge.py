"""The one judge of both lanes (adaptive_guide.evaluation.judge): goal region, GoalJudge,
outcomes, the goal region file, the stop watch."""

from __future__ import annotations

import pytest

from adaptive_guide.evaluation import judge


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


REGION = judge.GoalRegion(radius_base_m=0.35, radius_person_m=1.6)


def test_goal_judge_needs_base_and_person_in_the_region():
    j = judge.GoalJudge((10.0, 2.0), REGION)
    assert j.step(1.0, (9.0, 2.0), (7.8, 2.0)) is None  # base 1 m away
    assert j.step(2.0, (9.7, 2.0), (8.2, 2.0)) is None  # base in (0.3 m), person 1.8 m away
    assert j.base_arrived_s == 2.0
    assert j.step(2.5, (9.8, 2.0), None) is None  # no person pose: not reached
    v = j.step(3.0, (9.9, 2.0), (8.5, 2.0))
    assert v == judge.Verdict(judge.REACHED, "base and person in the goal region", 3.0)
    # the verdict stays, whatever comes after
    assert j.step(4.0, (0.0, 0.0), None, planner_aborted=True) == v
    assert j.base_arrived_s == 2.0


def test_goal_judge_with_the_planner_takes_its_success_for_the_base():
    j = judge.GoalJudge((10.0, 2.0), REGION, base_from_planner=True)
    # the base is 0.1 m from the goal but the planner has not succeeded: not yet
    assert j.step(1.0, (9.9, 2.0), (8.8, 2.0)) is None and j.base_arrived_s is None
    # the planner succeeded 0.5 m short (its own tolerance): the base criterion holds
    v = j.step(2.0, (9.5, 2.0), (8.8, 2.0), planner_succeeded=True)
    assert v.outcome == judge.REACHED and j.base_arrived_s == 2.0
    a = judge.GoalJudge((10.0, 2.0), REGION, base_from_planner=True)
    v = a.step(1.5, (3.0, 0.0), (1.8, 0.0), planner_aborted=True, planner_text="no path")
    assert v == judge.Verdict(judge.ABORTED, "obstacle_avoidance aborted: no path", 1.5)


def test_goal_region_comes_from_one_file_for_both_lanes(tmp_path):
    import yaml

    from adaptive_guide.bringup.config import CONFIG_PATH

    data = yaml.safe_load(judge.GOAL_REGION_PATH.read_text())
    assert judge.load_goal_region() == judge.GoalRegion(
        data["radius_base_m"], data["radius_person_m"]
    )
    assert judge.load_goal_region("validation") == judge.GoalRegion(
        data["validation_radius_base_m"], data["radius_person_m"]
    )
    # the bringup's config no longer carries its own copy of the radii
    assert not [k for k in yaml.safe_load(CONFIG_PATH.read_text()) if "goal_radius" in k]
    p = tmp_path / "g.yaml"
    p.write_text("radius_person_m: 2.0\nradius_base_m: 0.5\nvalidation_radius_base_m: 0.1\n")
    assert judge.load_goal_region("bringup", p) == judge.GoalRegion(0.5, 2.0)
    with pytest.raises(ValueError, match="kind"):
        judge.load_goal_region("poc")
