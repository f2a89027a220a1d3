"""The base's answer to each fault (evaluation/fault_response.py) on synthetic traces: a stop
from 0.5 m/s at 1.5 m/s^2 after a fault at 2 s, a resume 1 s after its end."""

from __future__ import annotations

import numpy as np
import pytest

from adaptive_guide.evaluation.fault_response import fault_response, response_summary


def _trace(fault_s: float = 2.0, end_s: float = 5.0, decel: float = 1.5, rate_hz: float = 50.0):
    """x(t) of a base at 0.5 m/s that brakes at ``decel`` from ``fault_s`` and, 1 s after
    ``end_s``, accelerates again at 0.5 m/s^2."""
    t = np.arange(0.0, 10.0, 1.0 / rate_hz)
    v = np.full_like(t, 0.5)
    brake = t >= fault_s
    v[brake] = np.maximum(0.5 - decel * (t[brake] - fault_s), 0.0)
    go = t >= end_s + 1.0
    v[go] = np.minimum(0.5 * (t[go] - end_s - 1.0), 0.5)
    x = np.concatenate([[0.0], np.cumsum(v[1:] * np.diff(t))])
    return t, np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1)


def test_stop_latency_deceleration_and_resume():
    t, base = _trace()
    ev = [{"kind": "e_stop", "t_s": 2.0, "end_s": 5.0}]
    (e,) = fault_response(ev, t, base)
    assert e["speed_at_fault_mps"] == pytest.approx(0.5, abs=0.01)
    # 0.5 -> 0.05 m/s at 1.5 m/s^2: 0.3 s (one 20 ms sample of slack)
    assert e["stopped_after_s"] == pytest.approx(0.3, abs=0.025)
    assert e["max_decel_mps2"] == pytest.approx(1.5, abs=0.1)
    # moving again 1 s after the end, above 0.05 m/s 0.1 s later
    assert e["resumed_after_s"] == pytest.approx(1.1, abs=0.025)
    assert "stopped_after_s" not in ev[0]  # the input is not changed
    s = response_summary([e])
    assert s["faults"] == 1 and s["late_stops"] == [] and s["late_resumes"] == []


def test_a_slow_stop_and_a_fault_that_never_ends_are_late():
    t, base = _trace(decel=0.5)  # 0.9 s to stop
    ev = [{"kind": "laser_dropout", "t_s": 2.0, "end_s": 5.0},
          {"kind": "let_go", "t_s": 2.0, "end_s": None},
          {"kind": "regrasp", "t_s": 4.0, "end_s": 4.0}]  # fmt: skip
    out = fault_response(ev, t, base)
    assert out[0]["stopped_after_s"] == pytest.approx(0.9, abs=0.025)
    assert out[1]["resumed_after_s"] is None
    assert "stopped_after_s" not in out[2]  # a clearing event is not a fault
    s = response_summary(out)
    assert s["faults"] == 2 and s["late_stops"] == ["laser_dropout", "let_go"]
    assert s["late_resumes"] == []  # the let_go never ended: nothing to resume from


def test_a_base_that_never_moves_again_is_a_late_resume():
    t, base = _trace(end_s=20.0)  # the resume would be after the trace
    (e,) = fault_response([{"kind": "odom_freeze", "t_s": 2.0, "end_s": 3.0}], t, base)
    assert e["resumed_after_s"] is None
    assert response_summary([e])["late_resumes"] == ["odom_freeze"]


def test_the_in_process_lane_reports_events_answers_and_stalls_on_the_walks_clock():
    """experiments.lane._fault_keys: emulator records (sim clock) shifted to the trace's clock
    (0 at the walk's start, t0 = 10 s here); a 40 s still spell without a fault is a stall."""
    from adaptive_guide.emulator.events import EventRecord
    from adaptive_guide.evaluation.trace import RunTrace
    from adaptive_guide.experiments.lane import _fault_keys

    t, base = _trace(fault_s=2.0, end_s=5.0)
    trace = RunTrace(t_s=list(t), base=[tuple(b) for b in base])
    for k in range(1, 2001):  # then 40 s still at the end
        trace.t_s.append(10.0 + 0.02 * k)
        trace.base.append(tuple(base[-1]))
    recs = [
        EventRecord(0, "e_stop", "start", 12.0, 1.0),
        EventRecord(0, "e_stop", "end", 15.0, 1.1),
    ]
    rep: dict = {}
    _fault_keys(rep, recs, trace, t0=10.0)
    (e,) = rep["events"]
    assert (e["t_s"], e["end_s"]) == (pytest.approx(2.0), pytest.approx(5.0))
    assert e["stopped_after_s"] == pytest.approx(0.3, abs=0.025)
    assert rep["fault_response"]["late_stops"] == []
    assert rep["stalls"]["count"] == 1 and rep["stalls"]["intervals"][0][0] > 9.0
