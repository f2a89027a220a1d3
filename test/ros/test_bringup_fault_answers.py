"""scripts/bringup on the shipped faults_corridor (one fault of each kind on the way, issue 12)
with the safety supervisor, in real time (at --rtf 0 the emulator starves the other nodes of the
two cores and their timers lag the clock: spurious silences): per fault the base's answer in
report.json (``events``, evaluation/fault_response.py, judged on /ground_truth/odom, which an
odom_freeze does not hold):
below 0.05 m/s within 0.5 s sim of a sensor dropout, an odom freeze and an e-stop, with the
deceleration bounded by base_admittance's brake; moving again within 3 s sim of every
fault's end; the goal reached with no stall and the hand force under 140 N.

The person's own faults (docs/safety.md "The person's own faults"): ``stop_walking`` (the
person stands, holding; the emulator's stance braces against the pull) is stopped by the
supervisor's ``person_stopped`` within 1 s (the person's own braking, ~0.3 s, comes first), and
``step_aside`` (the person walks sideways, holding) by ``person_side_step`` within 1 s (the
step takes ~0.3 s to cross the handle's direction at 0.3 m/s); the issue's 0.5 s for the two
stays open: ``test_person_faults_stop_the_base`` shows it (strict xfail). Here the let-go
strikes as the base resumes after the e-stop, and is judged by its resume."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from adaptive_guide.guidance.base_admittance import BaseAdmittanceParams
from adaptive_guide.params import load_yaml

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
SENSOR_AND_HAND = ("laser_dropout", "odom_freeze", "e_stop", "let_go")
#: the base must be below 0.05 m/s within 0.5 s of these
STOPS = ("laser_dropout", "odom_freeze", "e_stop")
PERSON = ("stop_walking", "step_aside")
#: finite differences of 20 Hz trace poses over 0.1 s read the 1.5 m/s^2 brake up to ~15 % high
DECEL_READ_FACTOR = 1.2


@pytest.fixture(scope="module")
def report(tmp_path_factory) -> dict:
    env = {k: v for k, v in os.environ.items()
           if k not in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")}  # fmt: skip
    out = tmp_path_factory.mktemp("faults") / "run"
    cmd = [sys.executable, str(ROOT / "scripts" / "bringup"), "--scenario", "faults_corridor",
           "--subject", "1", "--safety-supervisor", "--rtf", "1", "--timeout", "150",
           "--wall-timeout", "400", "--no-bag", "--no-plots", "--out-dir", str(out)]  # fmt: skip
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=500)
    rep = json.loads((out / "report.json").read_text())
    rep["_log"] = proc.stdout[-3000:] + proc.stderr[-3000:]
    return rep


def test_the_walk_reaches_the_goal_through_every_fault(report):
    assert report["outcome"] == "reached", report["_log"]
    assert report["collisions"] == 0 and report["stalls"]["count"] == 0
    kinds = {e["kind"] for e in report["events"]}
    assert set(SENSOR_AND_HAND + PERSON) <= kinds, kinds
    assert report["max_hand_force_n"] <= 140.0


def test_sensor_faults_and_the_e_stop_stop_the_base_within_half_a_second(report):
    brake = load_yaml(BaseAdmittanceParams, ROOT / "config" / "base_admittance.yaml")
    for e in report["events"]:
        if e["kind"] not in STOPS:
            continue
        assert e["speed_at_fault_mps"] > 0.15, e  # by travel (after_m): the base was walking
        assert e["stopped_after_s"] is not None and e["stopped_after_s"] <= 0.5, e
        assert e["max_decel_mps2"] <= DECEL_READ_FACTOR * brake.stop_deceleration[0], e


def test_every_fault_that_ended_is_followed_by_the_walk_within_3_s(report):
    ended = [e for e in report["events"] if "resumed_after_s" in e and e["end_s"] is not None]
    assert len(ended) >= len(SENSOR_AND_HAND + PERSON)
    for e in ended:
        assert e["resumed_after_s"] is not None and e["resumed_after_s"] <= 3.0, e
    assert report["fault_response"]["late_resumes"] == []


def test_a_person_who_stops_walking_stops_the_base_within_a_second(report):
    brake = load_yaml(BaseAdmittanceParams, ROOT / "config" / "base_admittance.yaml")
    e = next(e for e in report["events"] if e["kind"] == "stop_walking")
    assert e["speed_at_fault_mps"] > 0.15, e  # walking when the person stops
    assert e["stopped_after_s"] is not None and e["stopped_after_s"] <= 1.0, e
    assert e["max_decel_mps2"] <= DECEL_READ_FACTOR * brake.stop_deceleration[0], e
    assert any("person stopped walking" in s["reason"] for s in report["safety_stops"])


def test_a_person_who_steps_aside_stops_the_base_within_a_second(report):
    brake = load_yaml(BaseAdmittanceParams, ROOT / "config" / "base_admittance.yaml")
    steps = [e for e in report["events"] if e["kind"] == "step_aside"]
    assert len(steps) == 2, steps  # aside and back
    for e in steps:
        if e["speed_at_fault_mps"] <= 0.15:  # the base already stands (the step before's stop)
            continue
        assert e["stopped_after_s"] is not None and e["stopped_after_s"] <= 1.0, e
        assert e["max_decel_mps2"] <= DECEL_READ_FACTOR * brake.stop_deceleration[0], e
    assert any(e["speed_at_fault_mps"] > 0.15 for e in steps), steps  # one met a walking base
    trips = [s for s in report["safety_stops"] if "person stepped aside" in s["reason"]]
    # every trip answers a step (from its start to 1 s after its end): the walk's own corners
    # trip nothing
    during = [(e["t_s"], (e["end_s"] or e["t_s"] + 5.0) + 1.0) for e in steps]
    assert trips and all(any(a < s["start_s"] <= b for a, b in during) for s in trips), trips


@pytest.mark.xfail(strict=True, reason="open (issue 12): stop_walking stops in 0.6-0.9 s and "
                   "step_aside in 0.5-0.85 s, not 0.5 s")  # fmt: skip
def test_person_faults_stop_the_base(report):
    for e in report["events"]:
        if e["kind"] in PERSON:
            assert e["stopped_after_s"] is not None and e["stopped_after_s"] <= 0.5, e
