"""Speech cues (speech/cues.py): turns from the plan, cue texts, the repetition rule."""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest

from adaptive_guide.navigation.global_planner import GridPlanner
from adaptive_guide.params import ParamError, from_mapping, load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT
from adaptive_guide.speech import SpeechCuesParams
from adaptive_guide.speech.cues import (
    ABORTED,
    ACTIVE,
    SUCCEEDED,
    SpeechCues,
    find_turns,
    hold_sentence,
    metres,
    safety_sentence,
)

P = SpeechCuesParams()


def polyline(*corners, step=0.05) -> np.ndarray:
    """Points every ``step`` m along straight segments through ``corners``."""
    out = []
    for (x0, y0), (x1, y1) in itertools.pairwise(corners):
        n = max(1, round(math.hypot(x1 - x0, y1 - y0) / step))
        out += [(x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * i / n) for i in range(n)]
    out.append(corners[-1])
    return np.array(out)


def test_config_file_loads_and_bad_keys_are_named():
    p = load_yaml(SpeechCuesParams, PACKAGE_ROOT / "config" / "speech_cues.yaml", "/speech_cues")
    assert p.turn_min_rad == pytest.approx(0.8)
    with pytest.raises(ParamError, match="/speech_cues: turn_arm_m"):
        from_mapping(SpeechCuesParams, {"turn_arm_m": 0.1}, "/speech_cues")


def test_right_angle_turns_found_where_and_which_way():
    xy = polyline((0, 0), (8, 0), (8, 6), (14, 6))
    turns = find_turns(xy)
    assert [t.side for t in turns] == ["left", "right"]
    assert turns[0].s_m == pytest.approx(8.0, abs=0.21)
    assert (turns[0].x_m, turns[0].y_m) == pytest.approx((8.0, 0.0), abs=0.21)
    assert turns[1].s_m == pytest.approx(14.0, abs=0.21)
    assert math.degrees(turns[0].angle_rad) == pytest.approx(90.0, abs=1.0)
    assert math.degrees(turns[1].angle_rad) == pytest.approx(-90.0, abs=1.0)


@pytest.mark.parametrize("deg, found", [(30, 0), (40, 0), (60, 1), (135, 1)])
def test_only_turns_over_about_45_degrees(deg, found):
    a = math.radians(deg)
    xy = polyline((0, 0), (5, 0), (5 + 5 * math.cos(a), 5 * math.sin(a)))
    turns = find_turns(xy)
    assert len(turns) == found
    if found:
        assert math.degrees(turns[0].angle_rad) == pytest.approx(deg, abs=2.0)


def test_grid_stair_steps_are_no_turn():
    # an 8-connected grid path (0.05 m cells) on a 1:3 slope: 45 deg steps every 3 cells
    cells = [(0, 0)]
    for i in range(300):
        c, r = cells[-1]
        cells.append((c + 1, r + 1) if i % 3 == 0 else (c + 1, r))
    assert find_turns(np.array(cells) * 0.05) == []


def test_real_astar_plan_through_the_corridor_has_the_two_turns():
    # config/scenarios/corridor_two_turns.yaml's legs (2.4 m wide, walls 0.5 m inflated), on
    # 0.05 m cells; the A* hugs the inner corners and cuts them with 45 deg steps
    res = 0.05
    x0, y0 = -2.5, -1.2
    cost = np.full((int(8.4 / res), int(18.5 / res)), 254, np.uint8)  # rows y, cols x

    def free(xa, ya, xb, yb, margin=0.5):
        ca, cb = round((xa + margin - x0) / res), round((xb - margin - x0) / res)
        ra, rb = round((ya + margin - y0) / res), round((yb - margin - y0) / res)
        cost[ra:rb, ca:cb] = 0

    free(-2.5, -1.2, 9.2, 1.2)
    free(6.8, -1.2, 9.2, 7.2)
    free(6.8, 4.8, 16.0, 7.2)
    cell = lambda x, y: (round((x - x0) / res), round((y - y0) / res))  # noqa: E731
    path = GridPlanner().plan(cost, cell(0.0, 0.0), cell(14.0, 6.0), res)
    xy = path.cells * res + (x0, y0)
    turns = find_turns(xy)
    assert [t.side for t in turns] == ["left", "right"]
    # the A* leaves leg 1 on a 2.3 m diagonal (a 55 deg bend), and enters leg 3 at 90 deg
    assert [round(math.degrees(t.angle_rad)) for t in turns] == [55, -90]
    # the left turn at the first corner (inner corner at (6.8, 1.2) + the 0.5 m margin)
    assert math.hypot(turns[0].x_m - 7.3, turns[0].y_m - 0.7) < 0.8


def test_metres_spoken():
    assert [metres(d) for d in (0.2, 1.4, 2.6, 24.3)] == [
        "1 metre",
        "1 metre",
        "3 metres",
        "24 metres",
    ]


@pytest.mark.parametrize(
    "state, priority, text",
    [
        ("stop: grip released", "safety", "please take the handle"),
        ("stop: scan_front silent; grip released", "safety", "please take the handle"),
        ("stop: person stopped walking", "safety", "stopping: you have stopped"),
        ("stop: person stepped aside", "safety", "stopping: you stepped aside"),
        ("stop: hand force over 150 N", "safety", "stopping: you are pulling hard"),
        ("stop: tracker lost", "safety", "stopping: I cannot see you"),
        ("slow: tracker coasting too long", "guidance", "slowing down: I can hardly see you"),
        ("stop: odom silent", "safety", "stopping: a sensor is not answering"),
        ("stop: something new", "safety", "stopping"),
        ("estop", "safety", "emergency stop"),
    ],
)
def test_safety_state_cue_texts(state, priority, text):
    c = safety_sentence(state)
    assert (c.priority, c.text) == (priority, text)
    assert c.message() == f"[{priority}] {text}"


def test_stops_before_the_first_ok_are_the_start_up_except_grip_and_e_stop():
    cues = SpeechCues(dataclasses.replace(P, announce_after_s=1.0))
    assert cues.on_safety_state(0.0, "stop: no human_pose yet; tracker searching") == []
    assert cues.on_tick(3.0) == []
    assert cues.on_safety_state(3.5, "ok") == []  # nothing said: no "going on"
    assert cues.on_safety_state(4.0, "stop: tracker lost") == []
    assert [c.text for c in cues.on_tick(5.0)] == ["stopping: I cannot see you"]
    fresh = SpeechCues(P)
    assert [c.text for c in fresh.on_safety_state(0.0, "stop: grip released")] == [
        "please take the handle"
    ]


def test_ok_and_start_up_states_say_nothing():
    assert safety_sentence("ok") is None
    assert safety_sentence("stop: no scan_front yet; no odom yet") is None
    assert safety_sentence("garbage") is None


@pytest.mark.parametrize(
    "text, said",
    [
        ("hold: yielding to person 3", "waiting: someone is crossing"),
        ("hold: person 2 in the way", "waiting: someone is in the way"),
        ("hold: waiting for person 1 (in the way)", "waiting: someone is in the way"),
        ("hold: ttc 1.1 s to person 3 (arm)", "waiting: someone is coming close"),
        ("hold: ttc guard releasing (ttc 4.0 s to person 3)", None),
        ("local plan in collision: holding", "waiting: the way is blocked"),
        ("replanning: no path", "finding another way"),
        ("goal 3 active", None),
    ],
)
def test_hold_texts_from_the_planner_status(text, said):
    assert hold_sentence(text) == said


def walk(cues: SpeechCues, xy: np.ndarray, t0: float, speed_mps: float = 0.5):
    """The base along ``xy`` at ``speed_mps``, a pose every 0.2 s: the cues said, with times."""
    said = []
    t, s_done = t0, 0.0
    seg = np.hypot(*np.diff(xy, axis=0).T)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    while s_done <= s[-1]:
        x, y = np.interp(s_done, s, xy[:, 0]), np.interp(s_done, s, xy[:, 1])
        said += [(t, s_done, c.text) for c in cues.on_pose(t, x, y)]
        t += 0.2
        s_done += 0.2 * speed_mps
    return said


def test_a_walk_hears_start_distance_turns_ahead_and_arrival_in_order():
    cues = SpeechCues(P)
    plan = polyline((0, 0), (8, 0), (8, 6), (14, 6))
    out = cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    out += cues.on_plan(0.1, plan, "map")
    assert [c.message() for c in out] == ["[info] starting, 20 metres to go"]
    said = walk(cues, plan, 1.0)
    assert [x[2] for x in said] == ["turn left in 2 metres", "turn right in 2 metres"]
    # said 2.5 m before the corner (turn_announce_m), each once
    assert said[0][1] == pytest.approx(8.0 - 2.5, abs=0.2)
    assert said[1][1] == pytest.approx(14.0 - 2.5, abs=0.2)
    end = cues.on_status(50.0, "g1", SUCCEEDED, "goal 1 reached (0.10 m)")
    assert [c.message() for c in end] == ["[info] you have arrived"]
    assert cues.on_status(50.5, "g1", SUCCEEDED, "goal 1 reached (0.10 m)") == []


def test_a_replanned_turn_is_not_said_again_and_a_far_base_hears_nothing():
    cues = SpeechCues(P)
    plan = polyline((0, 0), (8, 0), (8, 6))
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    cues.on_plan(0.0, plan, "map")
    assert [c.text for c in cues.on_pose(1.0, 6.0, 0.0)] == ["turn left in 2 metres"]
    # a new plan 0.3 m off (the same corner), after the repeat window
    cues.on_plan(20.0, plan + (0.3, 0.0), "map")
    assert cues.on_pose(20.0, 6.5, 0.0) == []
    cues2 = SpeechCues(P)
    cues2.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    cues2.on_plan(0.0, plan, "map")
    assert cues2.on_pose(1.0, 6.0, 3.0) == []  # 3 m off the plan (max_plan_offset_m 1.5)


def test_a_replan_inside_a_corner_is_not_a_new_turn():
    # the corridor run: after "turn right in 2 metres" at (8, 6) a replan from the base inside
    # the corner bent 1.1 m further on, and "turn right now" followed
    cues = SpeechCues(P)
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    cues.on_plan(0.0, polyline((0, 0), (8, 0), (8, 6), (14, 6)), "map")
    assert [c.text for c in cues.on_pose(1.0, 8.0, 3.6)] == ["turn right in 2 metres"]
    cues.on_plan(20.0, polyline((8.4, 5.0), (9.2, 6.0), (14, 6)), "map")  # bend at 1.3 m
    assert cues.on_pose(20.0, 8.5, 5.1) == []
    cues.on_plan(21.0, polyline((8.6, 5.5), (9.0, 6.0), (14, 6)), "map")  # bend at 0.6 m
    assert cues._turns == [] and cues.on_pose(21.0, 8.6, 5.5) == []


def test_holds_are_said_once_they_last_and_going_on_when_they_end():
    cues = SpeechCues(dataclasses.replace(P, announce_after_s=1.0))
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    said = []
    for t in np.arange(0.0, 12.0, 0.1):  # the planner says the hold every cycle, 5 Hz ticks
        t = round(float(t), 1)
        said += [(t, c.text) for c in cues.on_status(t, "g1", ACTIVE, "hold: yielding to person 2")]
        said += [(t, c.text) for c in cues.on_tick(t)]
    assert said == [(1.0, "waiting: someone is crossing")]  # after 1 s, once per hold
    assert [c.text for c in cues.on_status(12.0, "g1", ACTIVE, "goal 1 active")] == ["going on"]
    # a hold of 0.6 s: neither the hold nor "going on"
    out = cues.on_status(13.0, "g1", ACTIVE, "hold: person 2 in the way")
    out += cues.on_tick(13.4) + cues.on_status(13.6, "g1", ACTIVE, "goal 1 active")
    assert out == []


def test_stops_grip_at_once_others_once_they_last_with_the_repeat_window():
    cues = SpeechCues(dataclasses.replace(P, announce_after_s=1.0, repeat_window_s=10.0))
    stop = cues.on_safety_state(0.0, "stop: grip released")
    assert [c.message() for c in stop] == ["[safety] please take the handle"]  # at once
    assert cues.on_tick(2.0) == []  # once per stop
    assert [c.text for c in cues.on_safety_state(3.0, "ok")] == ["going on"]
    # a sensor dropout of 0.4 s: the base brakes, nothing is said
    assert cues.on_safety_state(4.0, "stop: odom silent") == []
    assert cues.on_tick(4.2) == [] and cues.on_safety_state(4.4, "ok") == []
    # one of 1.5 s: said after 1 s, and the reason that follows in the same stop too
    assert cues.on_safety_state(5.0, "stop: odom silent") == []
    assert [c.text for c in cues.on_tick(6.0)] == ["stopping: a sensor is not answering"]
    assert cues.on_tick(6.2) == []
    got = cues.on_safety_state(6.3, "stop: tracker lost")
    assert [c.text for c in got] == ["stopping: I cannot see you"]
    assert cues.on_safety_state(6.5, "ok") == []  # "going on" was said 3.5 s ago
    # the grip again within the repeat window: not said; after it: said
    assert cues.on_safety_state(7.0, "stop: grip released") == []
    cues.on_safety_state(8.0, "ok")
    assert [c.text for c in cues.on_safety_state(20.0, "stop: grip released")] == [
        "please take the handle"
    ]
    assert [c.text for c in cues.on_safety_state(21.0, "ok")] == ["going on"]
    assert [c.text for c in cues.on_safety_state(40.0, "estop")] == ["emergency stop"]


def test_goal_events_left_to_a_destination_node():
    cues = SpeechCues(P)
    cues.on_places()
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    # it said the place and the distance: "starting" only
    assert [c.text for c in cues.on_plan(0.5, polyline((0, 0), (3, 4)), "map")] == ["starting"]
    assert cues.on_status(9.0, "g1", SUCCEEDED, "goal 1 reached") == []
    alone = SpeechCues(P)
    alone.on_status(0.0, "g2", ACTIVE, "goal 2 active")
    assert [c.text for c in alone.on_status(1.0, "g2", ABORTED, "no path")] == [
        "I cannot get there: stopping"
    ]


def test_a_plan_just_before_the_goal_status_still_gives_the_start_cue():
    cues = SpeechCues(P)
    assert cues.on_plan(0.0, polyline((0, 0), (0, 7)), "odom") == []
    assert [c.text for c in cues.on_status(0.3, "g1", ACTIVE, "goal 1 active")] == [
        "starting, 7 metres to go"
    ]


def test_bad_plans_are_ignored():
    cues = SpeechCues(P)
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    assert cues.on_plan(0.0, np.array([[0.0, 0.0], [math.nan, 1.0]]), "map") == []
    assert cues.on_plan(0.1, np.zeros((0, 2)), "map") == []
    assert cues.on_pose(0.2, 0.0, 0.0) == []
    assert cues.on_pose(0.2, math.inf, 0.0) == []


def test_a_bend_in_the_plans_last_metre_is_no_turn():
    # the Willow walk to hall east (43.75, 17.25, yaw -45 deg): the plan's last cells step
    # diagonally toward the goal's pose; find_turns sees a bend there (on a chord shorter than
    # its arm), which came and went between 1 Hz replans and was said "turn right in 1 metre"
    plan = polyline((35.0, 17.5), (43.58, 17.47), (43.75, 17.25))
    turns = find_turns(plan)
    assert len(turns) == 1 and turns[0].side == "right"
    assert math.hypot(turns[0].x_m - 43.6, turns[0].y_m - 17.45) < 0.3  # the last 0.5 m
    cues = SpeechCues(P)
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    cues.on_plan(0.0, plan, "map")
    assert cues._turns == []
    assert walk(cues, plan, 1.0) == []
    # a real corner 1.5 m before the end is still said
    cues = SpeechCues(P)
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    cues.on_plan(0.0, polyline((0, 0), (8, 0), (8, 1.5)), "map")
    assert [x[2] for x in walk(cues, polyline((0, 0), (8, 0), (8, 1.5)), 1.0)] == [
        "turn left in 2 metres"
    ]


@pytest.mark.parametrize(
    ("speed_mps", "lead_m", "text"),
    [(0.3, 2.5, "turn left in 2 metres"), (0.5, 2.5, "turn left in 2 metres"),
     (0.8, 4.0, "turn left in 4 metres"), (1.2, 6.0, "turn left in 6 metres")],
)  # fmt: skip
def test_the_turn_is_said_earlier_on_a_faster_walk(speed_mps, lead_m, text):
    # lead = max(turn_announce_m 2.5, speed x (turn_speech_s 2 + turn_reaction_s 3))
    cues = SpeechCues(P)
    plan = polyline((0, 0), (14, 0), (14, 6))
    cues.on_status(0.0, "g1", ACTIVE, "goal 1 active")
    cues.on_plan(0.0, plan, "map")
    said = walk(cues, plan, 1.0, speed_mps=speed_mps)
    assert [x[2] for x in said] == [text]
    assert said[0][1] == pytest.approx(14.0 - lead_m, abs=0.25)  # where the base was
    assert cues.speed_mps == pytest.approx(speed_mps, rel=0.02)
    # when the sentence (2 s) has been said the person still has 3 s to the corner
    assert (14.0 - said[0][1]) / speed_mps - P.turn_speech_s >= P.turn_reaction_s - 0.5


def test_speed_estimate_restarts_after_a_gap_and_ignores_a_clock_going_back():
    cues = SpeechCues(P)
    for i in range(20):
        cues.on_pose(i * 0.2, i * 0.2 * 1.0, 0.0)  # 1 m/s
    assert cues.speed_mps == pytest.approx(1.0, rel=0.05)
    cues.on_pose(100.0, 4.0, 0.0)  # 96 s later: a gap, no speed from it
    assert cues.speed_mps == 0.0
    cues.on_pose(99.0, 10.0, 0.0)  # the clock went back: ignored
    assert cues.speed_mps == 0.0
    assert cues.on_pose(99.2, float("nan"), 0.0) == [] and cues.speed_mps == 0.0
