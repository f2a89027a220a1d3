"""The safety supervisor's core in the in-process lane (experiments/lane_safety.py): a guided
walk whose person stops walking (the emulator's stance) is stopped by ``person_stopped``, not by
the physics alone, and goes on once the person walks again; nothing trips before (the start of
the walk included)."""

from __future__ import annotations

import dataclasses

import pytest

from adaptive_guide.emulator import load_scenario
from adaptive_guide.emulator.scenario import parse_events
from adaptive_guide.experiments.poc import planner_trial

pytestmark = pytest.mark.sim

STOP_AT_S, RESUME_AT_S = 7.0, 10.0


def walk_with(events: list[dict], timeout_s: float) -> dict:
    """corridor_two_turns, subject 6, adaptive, the supervisor's core in the loop, with
    ``events``: report.json's dict."""
    scn = dataclasses.replace(load_scenario("corridor_two_turns"), events=parse_events(events))
    res, _ = planner_trial("corridor_two_turns", scn, 6, "adaptive", 6, timeout_s, safety=True)
    return res.report


@pytest.fixture(scope="module")
def report() -> dict:
    stop = {"kind": "stop_walking", "at_s": STOP_AT_S}
    return walk_with([stop, {"kind": "resume_walking", "at_s": RESUME_AT_S}], 15.0)


def answered(report: dict, kind: str, reason: str, trip_within_s: float):
    """The fault ``kind`` met a walking base, which was below 0.05 m/s within 0.9 s and moving
    again within 3 s of its end, the first ``reason`` trip within ``trip_within_s`` of it
    (the event's t_s and the stops' start_s both count from the walk's start). Returns the
    event and the trips."""
    e = next(e for e in report["events"] if e["kind"] == kind)
    assert e["speed_at_fault_mps"] > 0.25  # walking
    assert e["stopped_after_s"] is not None and e["stopped_after_s"] <= 0.9, e
    assert e["resumed_after_s"] is not None and e["resumed_after_s"] <= 3.0, e
    trips = [s for s in report["safety_stops"] if reason in s["reason"]]
    assert trips and e["t_s"] < trips[0]["start_s"] <= e["t_s"] + trip_within_s, trips
    return e, trips


def test_the_person_who_stops_stops_the_base_through_the_supervisor(report):
    # the person's own braking (~0.3 s) + the 0.2 s window + the brake: ~0.7 s; without the
    # supervisor the base stops on the person's pull alone after 1.1-2.1 s (docs/safety.md)
    _, trips = answered(report, "stop_walking", "person stopped walking", 0.7)
    assert len(trips) == 1, trips  # the walk on after the resume trips nothing


def test_nothing_trips_while_the_walk_is_normal(report):
    walk = [s for s in report["safety_stops"] if "yet" not in s["reason"]]
    walk = [s for s in walk if "searching" not in s["reason"]]  # the tracker's first lock
    stop = next(e for e in report["events"] if e["kind"] == "stop_walking")
    assert all(s["start_s"] > stop["t_s"] for s in walk), walk
    assert report["collisions"] == 0 and report["max_hand_force_n"] <= 140.0


STEP_AT_S = 7.0


@pytest.fixture(scope="module")
def step_report() -> dict:
    return walk_with([{"kind": "step_aside", "at_s": STEP_AT_S, "distance_m": 0.25}], 25.0)


def test_a_person_who_steps_aside_stops_the_base_and_the_walk_goes_on(step_report):
    # ~0.3 s for the step to cross the handle's direction at 0.3 m/s, then the brake: ~0.6 s;
    # without the check the base went on (docs/safety.md)
    step, trips = answered(step_report, "step_aside", "person stepped aside", 0.6)
    assert all(s["start_s"] <= step["end_s"] + 1.0 for s in trips), trips  # nothing after it
    assert step_report["collisions"] == 0 and step_report["max_hand_force_n"] <= 140.0
