"""Issue 12 item 3: the guided person's identity is kept when another person walks close by
(0.3-0.6 m centre to centre): head-on, overtaking, and side by side at the same speed, on
either side; identity switches counted (estimate nearer the other person than the guided one,
and > 0.2 m from the guided one) must be 0, with one track (no re-lock)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.legs.metrics import identity_switches
from adaptive_guide.legs.synthetic import guided_walk, track_walk
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
FRAMES = guided_walk(lambda t: (0.0, 0.0) if t < 1.0 else (0.5, 0.0), 12.0, 0.02,
                     response_s=1.0, speed_mps=1.0)  # fmt: skip
T_MEET_S = 6.0


def passer(d_m: float, v_mps: float, side: int):
    """Another walker on the line side x d_m beside the guided person's (odom y = 0), at
    v_mps along x (negative: head-on), level with the guided person at T_MEET_S."""
    x0 = min(FRAMES, key=lambda f: abs(f.t_s - T_MEET_S)).person_xy[0]

    def others(t: float):
        x = x0 + v_mps * (t - T_MEET_S)
        heading = 0.0 if v_mps >= 0 else math.pi
        return [(np.array([x, side * d_m]), heading, 2 * math.pi * abs(v_mps) * t / 0.8)]

    return others


def switches(res) -> tuple[int, float]:
    """(identity switches onto the other person, largest error [m] to the guided one)."""
    n, prev, worst = 0, False, 0.0
    for o, g, others in zip(res.outputs, res.truth_base, res.others_base, strict=True):
        if o.person_xy is None:
            prev = False
            continue
        dg = float(np.hypot(*(o.person_xy - g)))
        now = dg > 0.2 and any(np.hypot(*(o.person_xy - q)) < dg for q in others)
        n += now and not prev
        prev, worst = now, max(worst, dg)
    return n, worst


@pytest.mark.parametrize("d_m", [0.3, 0.45, 0.6])
@pytest.mark.parametrize("v_mps", [-1.0, 1.3, 0.5])  # head-on, overtaking, side by side
@pytest.mark.parametrize("side", [1, -1])
def test_a_person_passing_close_never_takes_the_track(d_m, v_mps, side):
    tr = LegsTracker(P, info=lambda m: None)
    res = track_walk(tr, FRAMES, others=passer(d_m, v_mps, side), every=2)
    # the passer did come within d_m of the guided person (and stays in the lasers' view)
    gap = min(np.hypot(*(g - q[0])) for g, q in zip(res.truth_base, res.others_base, strict=True))
    assert gap <= d_m + 0.01
    n, worst = switches(res)
    assert n == 0
    # side by side at 0.3 m (shoulders touching: a body is ~0.45 m wide) for seconds, their
    # legs interleave 0.1 m apart and merge into shared clusters: the estimate is pulled
    # towards the neighbour (0.22-0.24 m measured) but stays with the guided person
    assert worst < (0.3 if (v_mps == 0.5 and d_m == 0.3) else 0.15)
    ids = [o.track_id for o in res.outputs]
    assert {i for i in ids[2:]} == {1}
    assert Status.LOST not in [o.status for o in res.outputs]
    # the CLEAR-MOT count agrees (0.75 m match threshold, as on the real bag)
    est = [o.person_xy for o in res.outputs]
    assert identity_switches(ids, est, res.truth_base) == 0


def test_identity_switch_count_counts_a_relock():
    truths = [np.zeros(2)] * 5
    est = [np.zeros(2), np.zeros(2), None, np.array([0.1, 0.0]), np.array([2.0, 0.0])]
    assert identity_switches([1, 1, 0, 2, 3], est, truths) == 1  # 1 -> 2; the 3 is no match
