"""Fault events inside the Emulator (PyBullet DIRECT): events that never fire leave the run bit
for bit unchanged; let_go drops the hand force and regrasp restores it; a step_aside fired by
base travel moves the person sideways; the records carry the sim time and the travel."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pybullet
import pytest

from adaptive_guide.emulator import Emulator, EmulatorParams, load_scenario
from adaptive_guide.emulator.scenario import Scenario

pytestmark = pytest.mark.sim


def _with_events(events: list[dict], base: str = "corridor_two_turns") -> Scenario:
    return dataclasses.replace(load_scenario(base), events=events)


def _drive(emu: Emulator, seconds: float, cmd=(0.3, 0.0, 0.0), chunk_s: float = 0.01):
    rows = []
    for _ in range(int(round(seconds / chunk_s))):
        emu.step(chunk_s, cmd_vel=cmd)
        rows.append((*emu.base_pose(), *emu.human_pose(), *emu.ee_wrench()[0]))
    return np.array(rows)


def test_events_that_never_fire_leave_the_run_bit_identical():
    runs = []
    for events in ([], [{"kind": "let_go", "at_s": 1e5}, {"kind": "e_stop", "after_m": 1e5,
                                                          "duration_s": 1.0}]):  # fmt: skip
        cid = pybullet.connect(pybullet.DIRECT)
        try:
            emu = Emulator(cid, EmulatorParams(), _with_events(events), subject_id=1, seed=0)
            runs.append(_drive(emu, 3.0, cmd=(0.5, 0.0, 0.1)))
            assert (emu.faults is None) == (not events)
        finally:
            pybullet.disconnect(cid)
    assert np.array_equal(runs[0], runs[1])
    assert runs[0][-1, 0] > 1.0  # it did drive


def test_let_go_drops_the_hand_force_and_regrasp_restores_it(bullet):
    _, cid = bullet
    scn = _with_events([{"kind": "let_go", "at_s": 1.0}, {"kind": "regrasp", "at_s": 2.0}])
    emu = Emulator(cid, EmulatorParams(), scn, subject_id=3, seed=0)
    before = _drive(emu, 1.0)
    assert np.linalg.norm(before[-1, 6:9]) > 2.0  # the base pulls the hand [N]
    emu.step(0.01, cmd_vel=(0.0, 0.0, 0.0))  # the base stops at the let_go
    stood = _drive(emu, 0.99, cmd=(0.0, 0.0, 0.0))
    assert np.abs(stood[:, 6:9]).max() == 0.0  # no hand on the handle
    assert not emu.walker.holding and emu.faults.active("let_go")
    after = _drive(emu, 1.0, cmd=(0.0, 0.0, 0.0))
    assert emu.walker.holding and not emu.faults.any_active()
    assert np.linalg.norm(after[-1, 6:9]) > 0.0
    got = [(r.kind, r.phase, round(r.t_s, 3)) for r in emu.event_records]
    assert got[:2] == [("let_go", "start", 1.0), ("regrasp", "start", 2.0)]
    # the handle was within reach: both end at once, one physics step after the regrasp
    assert got[2:] == [("let_go", "end", 2.001), ("regrasp", "end", 2.001)]
    assert emu.new_event_records() == emu.event_records and emu.new_event_records() == []


def test_step_aside_by_base_travel_moves_the_person_sideways(bullet):
    _, cid = bullet
    scn = _with_events(
        [
            {"kind": "let_go", "after_m": 0.3},
            {"kind": "step_aside", "after_m": 0.9, "distance_m": 0.4},
        ]
    )
    emu = Emulator(cid, EmulatorParams(), scn, subject_id=2, seed=0)
    at_start = None
    for _ in range(400):  # 4 s at 0.3 m/s: both fire on the way
        emu.step(0.01, cmd_vel=(0.3, 0.0, 0.0))
        if at_start is None and any(r.kind == "step_aside" for r in emu.event_records):
            at_start = emu.human_pose()  # within 10 ms of the start (< 4 mm of the step)
    rec = {r.kind: r for r in emu.event_records if r.phase == "start"}
    assert rec["let_go"].travelled_m == pytest.approx(0.3, abs=0.001)
    assert rec["step_aside"].travelled_m == pytest.approx(0.9, abs=0.001)
    assert rec["step_aside"].t_s == pytest.approx(rec["let_go"].t_s + 2.0, abs=0.02)
    _drive(emu, 2.0, cmd=(0.0, 0.0, 0.0))
    (x0, y0, th), (x1, y1, _) = at_start, emu.human_pose()
    left = -(x1 - x0) * math.sin(th) + (y1 - y0) * math.cos(th)
    ahead = (x1 - x0) * math.cos(th) + (y1 - y0) * math.sin(th)
    assert left == pytest.approx(0.4, abs=0.02)
    # the person let go 2 s before (the walk's damping m / c_x = 0.45 s): sideways only
    assert abs(ahead) < 0.03
    ends = [r for r in emu.event_records if r.kind == "step_aside" and r.phase == "end"]
    assert len(ends) == 1 and ends[0].t_s < rec["step_aside"].t_s + 0.4 / 0.4 + 1.0
    assert not emu.walker.side_stepping
