"""One leg seen (issue 12 item 3): Sigma_H of a walker whose leg is hidden for a few scans
(tracking._one_leg_centre), and the pair preferred to a one-cluster explanation when a swinging
leg leaves its coherence gate (tracking._associate)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from test_legs_tracker import DT, FAR_SENSOR, leg_arc, run

from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.legs.synthetic import Scene
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
#: the rule before: the hidden leg is the visible one plus the last offset, however old
STALE = dataclasses.replace(P, one_leg_offset_age_s=10.0)


def hidden_walk(t: float):
    """A walker behind the robot at its speed (in base_link the centre sways slowly), legs
    swinging +-0.2 m along the heading at a 1 Hz gait; the second leg hidden for 0.4 s in
    every 1.3 s (a bag, a passer-by's shadow), at other gait phases each time."""
    c = np.array([-1.45 + 0.05 * math.sin(0.5 * t), 0.1 * math.sin(0.3 * t)])
    legs = Scene().add_person(c, heading_rad=0.0, phase_rad=2 * math.pi * t, stride_m=0.4)
    sc = Scene()
    hide = t > 1.0 and (t % 1.3) < 0.4
    for i, leg in enumerate(legs):
        if not (hide and i == 1):
            sc.circles.append((float(leg[0]), float(leg[1]), 0.06))
    return sc, c


def one_leg_errors(params) -> tuple[np.ndarray, list]:
    outs, truths, _, _ = run(hidden_walk, 150, params)
    # never lost (a few coasting scans: the swinging leg out of its gate, the other hidden)
    assert Status.LOST not in [o.status for o in outs]
    e = np.array(
        [
            np.hypot(*(o.person_xy - g))
            for o, g in zip(outs, truths, strict=True)
            if o.n_legs_seen == 1
        ]
    )
    return e, outs


def test_a_walker_with_a_hidden_leg_is_not_moved_by_a_stale_offset():
    new, outs = one_leg_errors(P)
    old, _ = one_leg_errors(STALE)
    assert len(new) >= 20  # the hidden spells are one-leg scans
    # the stale offset flips sign every step (0.5 s): it puts Sigma_H up to a stride off (and
    # the tracker follows it: measured 0.26 m mean, 0.44 m max over 76 one-leg scans)
    assert old.max() > 0.3
    # the fresh offset, then the prediction constrained by the visible leg: measured 0.046 m
    # mean, 0.145 m max over 37 one-leg scans
    assert new.mean() < 0.08 and new.mean() < 0.5 * old.mean() and new.max() < 0.2
    assert {o.track_id for o in outs[1:]} == {1}


def test_a_standing_person_keeps_the_last_offset_after_it_is_old():
    """The offset's age only matters for a walker: standing, the prediction stays on the circle
    of half the leg separation around the visible leg, i.e. where the old offset puts it."""
    legs = [np.array([-1.35, 0.12]), np.array([-1.45, -0.12])]

    def scene_at(t):
        s = Scene()
        for i, leg in enumerate(legs):
            if not (1.0 <= t < 3.0 and i == 1):  # hidden for 2 s, 8 x one_leg_offset_age_s
                s.circles.append((*leg, 0.06))
        return s, np.mean(legs, axis=0)

    outs, truths, _, _ = run(scene_at, 40)
    assert P.one_leg_offset_age_s < 1.0
    hidden = outs[10:30]
    assert all(o.n_legs_seen == 1 for o in hidden)
    e = np.array([np.hypot(*(o.person_xy - g)) for o, g in zip(outs[1:], truths[1:], strict=True)])
    assert e.max() < 0.03


def swing_beyond_the_gate(extra=(), params=P):
    """A person standing at the expected place (legs at y = +-0.1 m), locked; then leg 1 swings
    0.25 m along -x in one scan (beyond the 0.2 m coherence gate) while leg 0 stays; extra:
    other leg-sized clusters in that scan."""
    tr = LegsTracker(params, warn=lambda m: None, info=lambda m: None)
    legs = np.array([[-1.4, 0.1], [-1.4, -0.1]])
    for k in range(5):
        out = tr.process_points(k * DT, np.vstack([leg_arc(c) for c in legs]), FAR_SENSOR)
    assert out.status == Status.TRACKING and out.n_legs_seen == 2
    swung = legs + [[0.0, 0.0], [-0.25, 0.0]]
    pts = np.vstack([leg_arc(c) for c in [*swung, *extra]])
    return tr.process_points(5 * DT, pts, FAR_SENSOR), swung


def test_a_leg_swinging_out_of_its_gate_is_taken_with_its_pair():
    out, swung = swing_beyond_the_gate()
    # both solid clusters (0.12 m wide) are the person's legs, nothing else is near: the pair
    # (Sigma_H 0.125 m from the prediction) wins over "leg 0, leg 1 hidden" (0 m from it)
    assert out.status == Status.TRACKING and out.n_legs_seen == 2
    legs = np.array(out.legs_xy)
    assert min(np.hypot(*(leg - swung[1])) for leg in legs) < 0.06
    # without the preference (pairs must be wider than any leg): by distance, one leg seen
    never = dataclasses.replace(P, pair_min_width_m=1.0)
    out, _ = swing_beyond_the_gate(params=never)
    assert out.n_legs_seen == 1


def test_an_ambiguous_pair_is_judged_by_distance_only():
    # a third solid cluster (a passer-by's leg) 0.35 m beside the swung leg: which two are the
    # person's is no longer clear, and the nearest explanation is kept (leg 0, leg 1 hidden)
    out, _ = swing_beyond_the_gate(extra=[np.array([-1.65, -0.45])])
    assert out.status == Status.TRACKING and out.n_legs_seen == 1
    assert np.hypot(*(out.person_xy - [-1.4, 0.0])) < 0.02
