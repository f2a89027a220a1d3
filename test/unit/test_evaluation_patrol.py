"""The patrol driver (evaluation/patrol.py) on scripted samples, and the bringup's patrol plan
(bringup/patrol.py) on an existing map: sequence mode judges every goal as a single run
(planner success and the person in the region), records time and path length, goes on after an
abort or a timed-out goal and ends after the last; loop mode keeps the benchmark's switch and
stall rules; a random patrol plan picks valid goals on the planner's map and report rows count
each leg's contacts and stalls."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.patrol import plan_patrol, planner_map_file
from adaptive_guide.bringup.planning import plan_nodes
from adaptive_guide.bringup.reporting import patrol_goal_rows
from adaptive_guide.emulator.scenario import load_scenario, scenario_path
from adaptive_guide.evaluation.judge import ABORTED, REACHED, TIMEOUT, GoalJudge, GoalRegion
from adaptive_guide.evaluation.patrol import LOOP, SEQUENCE, PatrolDriver
from adaptive_guide.navigation.places import MapRoom

REGION = GoalRegion(radius_base_m=0.35, radius_person_m=1.6)


def _driver(goals, **kw) -> PatrolDriver:
    return PatrolDriver(goals, lambda xy: GoalJudge(xy, REGION, base_from_planner=True), **kw)


def _walk(drv, t0, a, b, n, dt=0.5, person_lag_m=1.2, **status):
    """The base from a to b in n samples (the person ``person_lag_m`` behind along x)."""
    steps = []
    for i in range(1, n + 1):
        x = a[0] + (b[0] - a[0]) * i / n
        y = a[1] + (b[1] - a[1]) * i / n
        steps.append(drv.step(t0 + i * dt, (x, y), (x - person_lag_m, y), **status))
    return steps


def test_sequence_reaches_every_goal_in_turn():
    drv = _driver([(10.0, 0.0, 0.0), (10.0, 6.0, 1.57)], mode=SEQUENCE)
    assert drv.step(0.0, (0.0, 0.0), (-1.2, 0.0)).send is None  # the first goal was sent
    steps = _walk(drv, 0.0, (0.0, 0.0), (10.0, 0.0), 20)
    assert all(s.send is None and s.outcome is None for s in steps)  # not SUCCEEDED yet
    s = drv.step(10.5, (10.0, 0.0), (8.8, 0.0), planner_succeeded=True)
    assert s.send == (10.0, 6.0, 1.57) and s.outcome is None
    rec = drv.records[0]
    assert rec.outcome == REACHED and rec.duration_s == pytest.approx(10.5)
    assert rec.path_length_m == pytest.approx(10.0) and rec.straight_m == pytest.approx(10.0)
    # a SUCCEEDED status of the old goal does not reach the new one (6 m away)
    assert drv.step(11.0, (10.0, 0.5), (9.0, 0.0), planner_succeeded=True).outcome is None
    _walk(drv, 11.0, (10.0, 0.5), (10.0, 6.0), 11)
    s = drv.step(17.0, (10.0, 6.0), (10.0, 4.8), planner_succeeded=True)
    assert s.outcome == REACHED and s.reason == "patrol: all 2 goals reached"
    assert drv.goals_reached == 2 and drv.done
    rec = drv.records[1]
    assert rec.sent_s == 10.5 and rec.duration_s == pytest.approx(6.5)
    assert rec.path_length_m == pytest.approx(6.0)
    assert drv.step(18.0, (0.0, 0.0), None).outcome is None  # done: nothing more happens
    rows = drv.summary()
    assert [r["reached"] for r in rows] == [True, True] and rows[1]["goal"] == [10.0, 6.0, 1.57]


def test_sequence_needs_the_person_in_the_region():
    drv = _driver([(5.0, 0.0, 0.0)], mode=SEQUENCE)
    drv.step(0.0, (0.0, 0.0), (-1.2, 0.0))
    # base arrived (planner SUCCEEDED) but the person 2.5 m behind: not reached
    assert drv.step(5.0, (5.0, 0.0), (2.5, 0.0), planner_succeeded=True).outcome is None
    assert drv.step(6.0, (5.0, 0.0), (3.8, 0.0), planner_succeeded=True).outcome == REACHED


def test_sequence_goes_on_after_an_abort_and_a_timeout():
    goals = [(5.0, 0.0, 0.0), (5.0, 5.0, 0.0), (0.0, 5.0, 0.0)]
    drv = _driver(goals, mode=SEQUENCE, budgets_s=[100.0, 20.0, 100.0], status_grace_s=1.0)
    drv.step(0.0, (0.0, 0.0), (-1.2, 0.0))
    # an aborted status within the grace after sending is the previous goal's: ignored
    assert drv.step(0.5, (0.0, 0.0), (-1.2, 0.0), planner_aborted=True).outcome is None
    s = drv.step(2.0, (0.5, 0.0), (-0.7, 0.0), planner_aborted=True, planner_text="blocked")
    assert s.send == goals[1] and drv.records[0].outcome == ABORTED
    assert "blocked" in drv.records[0].reason
    assert drv.step(21.0, (0.5, 0.0), (-0.7, 0.0)).send is None  # 19 s of its 20 s
    s = drv.step(22.5, (0.5, 0.0), (-0.7, 0.0))
    assert s.send == goals[2] and drv.records[1].outcome == TIMEOUT
    assert drv.records[1].duration_s == pytest.approx(20.5)
    s = drv.step(40.0, (0.0, 5.0), (0.0, 3.8), planner_succeeded=True)
    assert s.outcome == ABORTED and s.reason == "patrol: 1 of 3 goals reached (missed: [1, 2])"


def test_sequence_ends_at_a_stall():
    goals = [(5.0, 0.0, 0.0), (5.0, 6.0, 0.0), (0.0, 6.0, 0.0)]
    drv = _driver(goals, mode=SEQUENCE, stall_s=30.0, still_m=0.5, budgets_s=[100.0] * 3)
    drv.step(0.0, (0.0, 0.0), (-1.2, 0.0))
    drv.step(5.0, (5.0, 0.0), (3.8, 0.0), planner_succeeded=True)  # goal 1 reached at 5 s
    # creeping 0.4 m back and forth for 40 s: less than 0.5 m from where it stopped
    for i in range(1, 80):
        s = drv.step(5.0 + 0.5 * i, (5.0, 0.4 * (i % 2)), None)
        if s.outcome is not None:
            break
    assert s.outcome == ABORTED and drv.done and 35.0 < 5.0 + 0.5 * i <= 35.5
    assert s.reason.startswith("patrol stalled at goal 2 of 3: the base moved less than 0.50 m")
    assert [r.outcome for r in drv.records] == [REACHED, ABORTED]


def test_loop_switches_near_the_goal_and_aborts_a_stall():
    goals = [(4.0, 0.0, 0.0), (4.0, 4.0, 0.0)]
    drv = _driver(goals, mode=LOOP, switch_m=1.5, stall_s=30.0)
    drv.step(0.0, (0.0, 0.0), None)
    assert drv.step(1.0, (2.4, 0.0), None).send is None  # 1.6 m before it
    assert drv.step(2.0, (2.6, 0.0), None).send == goals[1]  # within 1.5 m: pre-empted
    assert drv.step(3.0, (4.0, 2.6), None).send == goals[0]  # and round again
    assert drv.goals_reached == 2
    assert drv.step(33.0, (4.0, 2.6), None).outcome is None  # 30 s since the last goal
    s = drv.step(33.5, (4.0, 2.6), None)
    assert s.outcome == ABORTED and s.reason.startswith("patrol stalled: no goal for 30 s")


def test_driver_rejects_bad_arguments():
    with pytest.raises(ValueError, match="mode"):
        _driver([(1.0, 0.0, 0.0)], mode="spiral")
    with pytest.raises(ValueError, match="at least one goal"):
        _driver([], mode=SEQUENCE)
    with pytest.raises(ValueError, match="2 budgets for 1 goals"):
        _driver([(1.0, 0.0, 0.0)], mode=SEQUENCE, budgets_s=[1.0, 2.0])


def test_goal_rows_count_each_legs_contacts_and_stalls():
    goals = [
        {"index": 0, "sent_s": 10.0, "end_s": 30.0, "reached": True},
        {"index": 1, "sent_s": 30.0, "end_s": None, "reached": False},
    ]
    contacts = [{"start_s": 12.0}, {"start_s": 29.0}, {"start_s": 45.0}]
    rows = patrol_goal_rows(goals, contacts, {"intervals": [[50.0, 90.0]]})
    assert [(r["contacts"], r["stalls"]) for r in rows] == [(2, 0), (1, 1)]


@pytest.fixture(scope="module")
def open_lab_specs(tmp_path_factory):
    cfg = BringupParams(scenario="open_lab")
    scenario = load_scenario("open_lab")
    specs, _ = plan_nodes(cfg, scenario_path("open_lab"), scenario, tmp_path_factory.mktemp("r"))
    return cfg, scenario, specs


def test_random_patrol_plan_on_open_lab(open_lab_specs):
    cfg, scenario, specs = open_lab_specs
    map_file = planner_map_file(specs)
    assert map_file.endswith("config/maps/open_lab.yaml")
    rp = cfg.random_patrol
    plan = plan_patrol("random", specs, scenario, 6, 3, rp)
    again = plan_patrol("random", specs, scenario, 6, 3, rp)
    assert plan.goals == again.goals and len(plan.goals) == 6
    room = MapRoom.from_yaml(map_file)
    prev = (scenario.start.x_m, scenario.start.y_m)
    for g, p, budget in zip(plan.goals, plan.picked, plan.budgets_s, strict=True):
        assert room.check(g) is None and room.reachable(prev, g[:2])
        assert math.hypot(g[0] - prev[0], g[1] - prev[1]) >= 5.0
        assert budget == pytest.approx(60.0 + p.path_length_m / 0.15)
        prev = g[:2]
    rep = plan.report()
    assert rep["kind"] == "random" and len(rep["planned_path_length_m"]) == 6
    assert plan_patrol(None, specs, scenario, 6, 3, rp) is None
    loop = plan_patrol("loop", specs, scenario, 6, 3, rp)
    assert loop.budgets_s is None and len(loop.goals) == len(scenario.reference_path_m)


def test_random_patrol_needs_a_map(open_lab_specs):
    cfg, scenario, specs = open_lab_specs
    no_map = [s for s in specs if s.name != "map_publisher"]
    with pytest.raises(ValueError, match="needs the planner node with a map"):
        plan_patrol("random", no_map, scenario, 2, 0, cfg.random_patrol)
    with pytest.raises(ValueError, match="patrol must be one of"):
        plan_patrol("zigzag", specs, scenario, 2, 0, cfg.random_patrol)
