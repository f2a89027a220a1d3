"""evaluation.stalls: the base still > 30 s sim while no fault is active and not reached."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.evaluation.stalls import fault_intervals, find_stalls, still_mask

DT = 0.05  # the bringup's 20 Hz samples


def _trace(segments):
    """A base trace from (duration [s], vx [m/s], yaw rate [rad/s]) segments at DT."""
    t, x, yaw = [0.0], [0.0], [0.0]
    for dur, vx, wz in segments:
        for _ in range(int(round(dur / DT))):
            t.append(t[-1] + DT)
            x.append(x[-1] + vx * DT)
            yaw.append(math.remainder(yaw[-1] + wz * DT, 2 * math.pi))
    base = np.column_stack([x, np.zeros(len(x)), yaw])
    return np.array(t), base


def test_a_long_still_spell_is_one_stall_with_its_interval():
    t, base = _trace([(10, 0.5, 0), (45, 0.0, 0), (10, 0.5, 0)])
    s = find_stalls(t, base)
    assert s["count"] == 1
    (t0, t1), = s["intervals"]  # fmt: skip
    assert t0 == pytest.approx(10.0, abs=DT + 1e-9) and t1 == pytest.approx(55.0, abs=DT + 1e-9)
    assert s["total_s"] == pytest.approx(45.0, abs=2 * DT)


def test_short_spells_slow_motion_and_turning_on_the_spot_are_no_stalls():
    t, base = _trace([(5, 0.5, 0), (29, 0.0, 0), (1, 0.5, 0), (29, 0.0, 0), (5, 0.5, 0)])
    assert find_stalls(t, base)["count"] == 0  # two 29 s spells: neither over 30 s
    t, base = _trace([(40, 0.06, 0)])  # creeping above 0.05 m/s: moving
    assert find_stalls(t, base)["count"] == 0
    t, base = _trace([(40, 0.0, 0.3)])  # turning on the spot (searching)
    assert find_stalls(t, base)["count"] == 0
    t, base = _trace([(40, 0.04, 0)])  # below the threshold: still
    assert find_stalls(t, base)["count"] == 1


def test_a_stall_running_to_the_end_of_the_run_counts():
    t, base = _trace([(5, 0.5, 0), (120, 0.0, 0)])  # stopped for good: the timeout
    s = find_stalls(t, base)
    assert s["count"] == 1 and s["intervals"][0][1] == pytest.approx(t[-1])


def test_active_faults_and_the_goal_reached_are_not_stalls():
    t, base = _trace([(5, 0.5, 0), (60, 0.0, 0), (5, 0.5, 0)])
    # a fault active for most of the still spell: 5..45 s, still 45..65 is 20 s only
    assert find_stalls(t, base, faults=[(4.0, 45.0)])["count"] == 0
    # the fault cleared at 20 s: still 20..65 s (45 s) is a stall, counted from the clear
    s = find_stalls(t, base, faults=[(4.0, 20.0)])
    assert s["count"] == 1 and s["intervals"][0][0] == pytest.approx(20.0, abs=DT + 1e-9)
    # reached at 6 s: standing at the goal afterwards is no stall
    assert find_stalls(t, base, reached_s=6.0)["count"] == 0


def test_fault_intervals_of_report_events():
    events = [
        {"kind": "e_stop", "t_s": 3.0, "end_s": 5.0},
        {"kind": "resume_walking", "t_s": 7.0, "end_s": 7.0},  # instant
        {"kind": "let_go", "t_s": 9.0, "end_s": None},  # never regrasped: to the end
    ]
    assert fault_intervals(events) == [(3.0, 5.0), (9.0, math.inf)]


def test_still_mask_edges():
    assert still_mask([], np.zeros((0, 3))).size == 0
    assert not still_mask([0.0], [[0, 0, 0]]).any()
    # a yaw wrap from +pi to -pi is no rotation
    m = still_mask([0.0, 0.05, 0.10], [[0, 0, 3.14159], [0, 0, -3.14159], [0, 0, -3.14159]])
    assert m.all()


def test_fault_event_log_merges_start_and_end_records():
    from adaptive_guide.evaluation.fault_events import FaultEventLog

    log = FaultEventLog()
    rec = {"index": 1, "kind": "e_stop", "t_s": 12.0, "travelled_m": 3.0, "duration_s": 2.0}
    assert log.add({**rec, "phase": "start"})
    assert log.add({"index": 0, "kind": "let_go", "phase": "start", "t_s": 5.0,
                    "travelled_m": 1.0, "keep_walking": False})  # fmt: skip
    assert log.add({**rec, "phase": "end", "t_s": 14.0})
    assert not log.add({"index": 2, "kind": "e_stop", "phase": "middle", "t_s": 1.0,
                        "travelled_m": 0.0})  # fmt: skip
    assert not log.add({"kind": "e_stop"}) and log.bad == 2
    evs = log.events(goal_s=2.0)
    assert [e["kind"] for e in evs] == ["let_go", "e_stop"]
    assert evs[0]["end_s"] is None and evs[0]["after_goal_s"] == 3.0
    assert evs[1] == {"index": 1, "kind": "e_stop", "t_s": 12.0, "end_s": 14.0,
                      "travelled_m": 3.0, "duration_s": 2.0, "end_travelled_m": 3.0,
                      "after_goal_s": 10.0}  # fmt: skip
    assert fault_intervals(evs) == [(5.0, math.inf), (12.0, 14.0)]
