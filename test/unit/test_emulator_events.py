"""Fault events: the scenario schema (errors name the key's full name and the file) and the
ROS-free timeline (fires at at_s, at after_m of travel, durations end, conditions end)."""

from __future__ import annotations

import math

import pytest

from adaptive_guide.emulator.events import END, START, EventTimeline
from adaptive_guide.emulator.scenario import (
    EVENT_KINDS,
    EStop,
    LaserDropout,
    LetGo,
    Scenario,
    StepAside,
    load_scenario,
    parse_events,
)
from adaptive_guide.params import ParamError


def test_every_kind_parses_with_its_si_keys():
    evs = parse_events(
        [
            {"kind": "let_go", "at_s": 1.0, "keep_walking": True},
            {"kind": "regrasp", "at_s": 2.0},
            {"kind": "stop_walking", "after_m": 3.0},
            {"kind": "resume_walking", "after_m": 4.0},
            {"kind": "step_aside", "at_s": 5, "distance_m": -0.4},
            {"kind": "laser_dropout", "at_s": 6, "topic": "/scan_rear", "duration_s": 1.5},
            {"kind": "odom_freeze", "after_m": 7, "duration_s": 2},
            {"kind": "e_stop", "at_s": 8, "duration_s": 3},
        ]
    )
    assert [e.kind for e in evs] == list(EVENT_KINDS)
    assert evs[0] == LetGo(at_s=1.0, keep_walking=True)
    assert evs[4] == StepAside(at_s=5.0, distance_m=-0.4)
    assert evs[5].details() == {"topic": "/scan_rear", "duration_s": 1.5}
    assert evs[6].after_m == 7.0 and evs[6].at_s is None and evs[6].duration == 2.0
    assert evs[1].duration is None


def test_the_faults_corridor_scenario_has_every_kind():
    s = load_scenario("faults_corridor")
    assert {e.kind for e in s.events} == set(EVENT_KINDS)
    # the same world as the corridor of the demo, and the same map for the planner
    corridor = load_scenario("corridor_two_turns")
    assert (s.walls, s.boxes, s.start, s.goal) == (corridor.walls, corridor.boxes,
                                                   corridor.start, corridor.goal)  # fmt: skip
    from adaptive_guide.navigation.map_io import load_map
    from adaptive_guide.robot_description import PACKAGE_ROOT

    maps = PACKAGE_ROOT / "config" / "maps"
    a, b = load_map(maps / "faults_corridor.yaml"), load_map(maps / "corridor_two_turns.yaml")
    assert (a.data == b.data).all() and (a.origin_x_m, a.origin_y_m) == (b.origin_x_m, b.origin_y_m)


def test_no_events_key_means_no_events():
    assert load_scenario("corridor_two_turns").events == ()


@pytest.mark.parametrize(
    ("entry", "message"),
    [
        ("{kind: fly, at_s: 1}", r"events\[1\]/kind: unknown event kind 'fly'"),
        ("{at_s: 1}", r"events\[1\]/kind: missing parameter"),
        ("{kind: e_stop, duration_s: 1}", r"events\[1\]: e_stop needs exactly one of at_s"),
        ("{kind: let_go, at_s: 1, after_m: 2}", r"events\[1\]: let_go needs exactly one"),
        ("{kind: e_stop, at_s: 1, duration_s: -1}", r"events\[1\]/duration_s: -1.0 is below"),
        ("{kind: odom_freeze, at_s: 1, duration_s: 0}", r"events\[1\]/duration_s: 0.0 is below"),
        ("{kind: e_stop, at_s: 1}", r"events\[1\]/duration_s: missing parameter"),
        ("{kind: step_aside, at_s: 1}", r"events\[1\]/distance_m: missing parameter"),
        ("{kind: step_aside, at_s: 1, distance_m: 0}", r"events\[1\]: distance_m: a side step"),
        ("{kind: let_go, at_s: -2}", r"events\[1\]/at_s: -2.0 is below its minimum"),
        ("{kind: let_go, at_s: .nan}", r"events\[1\]/at_s: NaN"),
        (
            "{kind: laser_dropout, at_s: 1, topic: /scan, duration_s: 1}",
            r"events\[1\]: topic: '/scan' is not a scan topic",
        ),
        ("{kind: regrasp, at_s: 1, distance_m: 1}", r"events\[1\]/distance_m: unknown parameter"),
        ("7", r"events\[1\]: expected a mapping"),
    ],
)
def test_schema_errors_stop_the_load_naming_the_key_and_the_file(tmp_path, entry, message):
    f = tmp_path / "bad.yaml"
    f.write_text(f"events:\n  - {{kind: regrasp, at_s: 0}}\n  - {entry}\n")
    with pytest.raises(ParamError, match=message + r".*bad\.yaml"):
        load_scenario(f)


def test_events_must_be_a_list(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("events: {kind: let_go}\n")
    with pytest.raises(ParamError, match=r"events: expected a list.*bad\.yaml"):
        load_scenario(f)


def _run(tl: EventTimeline, t_end_s: float, speed_mps: float = 0.0, dt_s: float = 0.001, **kw):
    """Step the timeline at dt_s with the base moving at speed_mps; the records."""
    out = []
    for k in range(1, int(round(t_end_s / dt_s)) + 1):
        t = k * dt_s
        out += tl.step(t, speed_mps * t, **kw)
    return out


def test_fires_at_at_s_and_ends_after_its_duration():
    tl = EventTimeline([EStop(at_s=2.0, duration_s=1.5)])
    recs = _run(tl, 2.5)
    assert [(r.kind, r.phase) for r in recs] == [("e_stop", START)]
    assert recs[0].t_s == pytest.approx(2.0, abs=1e-9)
    assert tl.e_stop and tl.any_active()
    recs = []
    for k in range(2501, 4001):
        recs += tl.step(k * 0.001, 0.0)
    assert [(r.phase, round(r.t_s, 6)) for r in recs] == [(END, 3.5)]
    assert not tl.e_stop and not tl.any_active() and not tl.pending


def test_fires_after_m_of_base_travel_and_not_before():
    tl = EventTimeline([LaserDropout(after_m=3.0, topic="/scan_front", duration_s=1.0)])
    recs = _run(tl, 5.0, speed_mps=0.5)  # 3 m at 6 s: not yet
    assert recs == [] and not tl.laser_dropped("/scan_front")
    recs = []
    for k in range(5001, 7501):
        t = k * 0.001
        recs += tl.step(t, 0.5 * t)
        if 6.0 < t < 6.99:
            assert tl.laser_dropped("/scan_front") and not tl.laser_dropped("/scan_rear")
    assert [(r.phase, round(r.t_s, 3), round(r.travelled_m, 3)) for r in recs] == [
        (START, 6.0, 3.0),
        (END, 7.0, 3.5),
    ]


def test_the_at_s_clock_starts_at_its_origin():
    tl = EventTimeline(
        [EStop(at_s=1.0, duration_s=1.0), LetGo(after_m=0.5)], origin_s=None
    )  # held: after_m still fires
    recs = _run(tl, 3.0, speed_mps=0.5)
    assert [r.kind for r in recs] == ["let_go"]
    tl.origin_s = 3.0
    recs = [r for k in range(3001, 4101) for r in tl.step(k * 0.001, 1.5)]
    assert [(r.kind, r.phase, round(r.t_s, 3)) for r in recs] == [("e_stop", START, 4.0)]


def test_several_events_overlap_and_end_in_their_own_time():
    tl = EventTimeline(
        parse_events(
            [
                {"kind": "laser_dropout", "at_s": 1.0, "topic": "/scan_front", "duration_s": 2},
                {"kind": "laser_dropout", "at_s": 2.0, "topic": "/scan_rear", "duration_s": 2},
                {"kind": "odom_freeze", "at_s": 2.0, "duration_s": 0.5},
                {"kind": "laser_dropout", "at_s": 2.5, "topic": "/scan_front", "duration_s": 2},
            ]
        )
    )
    seen = {}
    for k in range(1, 5001):
        t = k * 0.001
        tl.step(t, 0.0)
        if k % 250 == 0:
            seen[t] = (tl.laser_dropped("/scan_front"), tl.laser_dropped("/scan_rear"),
                       tl.odom_frozen)  # fmt: skip
    assert seen[1.5] == (True, False, False)
    assert seen[2.25] == (True, True, True)
    assert seen[3.25] == (True, True, False)  # the second front dropout holds it
    assert seen[4.25] == (True, False, False)
    assert seen[5.0] == (False, False, False)


def test_grip_events_end_when_the_hand_holds_again():
    tl = EventTimeline(parse_events([{"kind": "let_go", "at_s": 1.0},
                                     {"kind": "regrasp", "at_s": 2.0}]))  # fmt: skip
    # the hand still holds at the step the let_go fires: it is not ended by that
    recs = tl.step(1.0, 0.0, holding=True)
    assert [(r.kind, r.phase) for r in recs] == [("let_go", START)]
    assert tl.step(1.5, 0.0, holding=False) == []
    recs = tl.step(2.0, 0.0, holding=False)
    assert [(r.kind, r.phase) for r in recs] == [("regrasp", START)]
    assert tl.step(2.5, 0.0, holding=False) == [] and len(tl.active()) == 2
    recs = tl.step(2.6, 0.0, holding=True)
    assert [(r.kind, r.phase, r.t_s) for r in recs] == [("let_go", END, 2.6), ("regrasp", END, 2.6)]
    # without a walker (holding None) a let_go never ends
    tl = EventTimeline([LetGo(at_s=0.0)])
    _run(tl, 1.0, holding=None)
    assert [e.kind for e in tl.active()] == ["let_go"]


def test_resume_ends_stop_walking_and_a_side_step_ends_when_done():
    tl = EventTimeline(
        parse_events(
            [
                {"kind": "stop_walking", "at_s": 1.0},
                {"kind": "resume_walking", "at_s": 3.0},
                {"kind": "step_aside", "at_s": 4.0, "distance_m": 0.5},
            ]
        )
    )
    recs = _run(tl, 3.5, holding=True)
    got = [(r.index, r.kind, r.phase, round(r.t_s, 3)) for r in recs]
    assert got == [
        (0, "stop_walking", START, 1.0),
        (1, "resume_walking", START, 3.0),
        (0, "stop_walking", END, 3.0),
        (1, "resume_walking", END, 3.0),
    ]
    assert tl.step(4.0, 0.0, holding=True, side_stepping=False)[0].phase == START
    assert tl.step(4.1, 0.0, holding=True, side_stepping=True) == []
    recs = tl.step(5.2, 0.0, holding=True, side_stepping=False)
    assert [(r.kind, r.phase, r.t_s) for r in recs] == [("step_aside", END, 5.2)]
    assert not tl.any_active()


def test_records_serialise_flat_with_the_kinds_keys():
    tl = EventTimeline([LaserDropout(at_s=0.0, topic="/scan_rear", duration_s=1.0)])
    (rec,) = tl.step(0.0, 0.25)
    d = rec.as_dict()
    assert d == {"index": 0, "kind": "laser_dropout", "phase": "start", "t_s": 0.0,
                 "travelled_m": 0.25, "topic": "/scan_rear", "duration_s": 1.0}  # fmt: skip
    assert all(not isinstance(v, float) or math.isfinite(v) for v in d.values())


def test_scenario_accepts_built_events():
    s = Scenario(events=[LetGo(at_s=1.0), {"kind": "regrasp", "at_s": 2.0}])
    assert [e.kind for e in s.events] == ["let_go", "regrasp"]
