"""The people tracker (navigation/people.py) on synthetic leg points: two pedestrians who cross
keep their ids, velocities within 0.1 m/s after 1 s, the prediction's uncertainty grows with
the prediction time, a pedestrian who stops becomes static after the patience time (and is then
marked; something that never moved is static at once), NaN points and stamps are ignored."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.navigation.people import PeopleParams, PeopleTracker, PredictedPerson

LEG_R = 0.055  # [m] the emulator's pedestrian leg radius
RATE_S = 0.1  # one update per 0.1 s [s] (the planner feeds one per scan, 25 Hz a laser)
#: confirm_hits at this rate: 3 updates = 0.3 s, what the default 8 scans are at 25 Hz
P10 = PeopleParams(confirm_hits=3)


def _leg_points(centre, sensor, rng, n=7, noise=0.005):
    """The arc of a leg (a circle of LEG_R around ``centre``) that faces ``sensor``."""
    c = np.asarray(centre, float)
    a0 = math.atan2(sensor[1] - c[1], sensor[0] - c[0])
    a = a0 + np.linspace(-1.2, 1.2, n)
    return c + LEG_R * np.column_stack([np.cos(a), np.sin(a)]) + rng.normal(0, noise, (n, 2))


def _person_points(xy, heading, sensor, rng, sep=0.2):
    """Both legs of a person at ``xy`` walking along ``heading`` [rad], ``sep`` apart."""
    side = np.array([-math.sin(heading), math.cos(heading)]) * sep / 2
    return np.vstack([_leg_points(np.asarray(xy) + s * side, sensor, rng) for s in (1, -1)])


def _track_one(tr, xy0, v, t_end, rng, sensor=(0.0, 0.0)):
    xy0, v = np.asarray(xy0, float), np.asarray(v, float)
    heading = math.atan2(v[1], v[0]) if np.hypot(*v) > 0 else 0.0
    for k in range(int(round(t_end / RATE_S)) + 1):
        t = k * RATE_S
        tr.update(_person_points(xy0 + v * t, heading, sensor, rng), t, np.asarray(sensor))
    return t


def _ids_and_errors(tr, t, truth):
    """{id: (position error [m], velocity error [m/s])} of the confirmed people against the
    true states ``truth`` [(x, y, vx, vy)], each matched to its nearest."""
    out = {}
    for q in tr.people(t):
        errs = [
            (math.hypot(q.x - x, q.y - y), math.hypot(q.vx - vx, q.vy - vy), i)
            for i, (x, y, vx, vy) in enumerate(truth)
        ]
        pe, ve, i = min(errs)
        out[q.id] = (pe, ve, i)
    return out


def test_two_crossing_pedestrians_keep_their_ids_and_velocities():
    rng = np.random.default_rng(1)
    tr = PeopleTracker(P10)
    owner: dict[int, int] = {}  # track id -> pedestrian index
    worst_v_after_1s = 0.0
    closest = np.inf
    for k in range(41):
        t = k * RATE_S
        a = np.array([-2.0 + 1.0 * t, 3.0])  # east at 1 m/s
        b = np.array([0.0, 0.5 + 1.0 * t])  # north at 1 m/s, 0.5 m behind the crossing point
        closest = min(closest, float(np.hypot(*(a - b))))
        pts = np.vstack(
            [_person_points(a, 0.0, (0, 0), rng), _person_points(b, math.pi / 2, (0, 0), rng)]
        )
        tr.update(pts, t, np.zeros(2))
        res = _ids_and_errors(tr, t, [(*a, 1.0, 0.0), (*b, 0.0, 1.0)])
        if k >= 3:
            assert len(res) == 2, res
        for tid, (pe, ve, i) in res.items():
            assert owner.setdefault(tid, i) == i, "a track jumped to the other pedestrian"
            assert pe < 0.1
            if t >= 1.0:
                worst_v_after_1s = max(worst_v_after_1s, ve)
    assert closest < 0.4  # they did pass within a person radius of each other
    assert sorted(owner) == [0, 1]  # two ids for the whole walk
    assert worst_v_after_1s < 0.1


def test_prediction_uncertainty_grows_with_the_prediction_time():
    rng = np.random.default_rng(2)
    tr = PeopleTracker()
    t = _track_one(tr, (3.0, 0.0), (0.0, 0.8), 1.0, rng)
    (q,) = tr.people(t)
    assert 0.0 < q.sigma0_m < 0.06 and q.sigma_growth_mps > 0.1
    s = [q.sigma_m(dt) for dt in (0.0, 0.2, 0.5)]
    assert s[0] < s[1] < s[2] <= q.sigma_max_m
    x, y, r = q.at(0.5)
    assert (x, y) == pytest.approx((q.x + 0.5 * q.vx, q.y + 0.5 * q.vy)) and r > q.at(0.0)[2]
    # not seen for 0.4 s: the estimate at now is less certain than the fresh one
    (later,) = tr.people(t + 0.4)
    assert later.sigma0_m > q.sigma0_m
    assert later.y == pytest.approx(q.y + 0.4 * q.vy, abs=1e-9)


def test_a_pedestrian_who_stops_becomes_static_after_the_patience_time():
    rng = np.random.default_rng(3)
    tr = PeopleTracker(P10, patience_s=3.0)
    static_at, unmarked = None, []
    for k in range(80):  # walks at 0.8 m/s for 1 s, then stands at (2.8, 1.0)
        t = k * RATE_S
        pts = _person_points((2.0 + 0.8 * min(t, 1.0), 1.0), 0.0, (0, 0), rng)
        keep = tr.update(pts, t, np.zeros(2))
        (q,) = tr.people(t) or (None,)
        if q is not None and q.static and static_at is None:
            static_at = t
        unmarked.append(bool(keep.any()))
    # still (< 0.15 m/s) a few cycles after 1.0 s, then the 3 s of patience
    assert static_at is not None and 4.0 <= static_at <= 4.8, static_at
    assert all(unmarked[5:38]) and not any(unmarked[50:])  # predicted first, then marked
    # walks on: moving again, unmarked again
    for k in range(10):
        t = 8.0 + k * RATE_S
        keep = tr.update(_person_points((2.8 + 0.8 * k * RATE_S, 1.0), 0.0, (0, 0), rng), t)
    (q,) = tr.people(t)
    assert not q.static and keep.all()


def test_something_leg_sized_that_never_moved_is_static_at_once():
    rng = np.random.default_rng(5)
    tr = PeopleTracker(P10, patience_s=3.0)
    for k in range(4):  # a post (or someone standing): an obstacle from its confirmation on
        keep = tr.update(_leg_points((1.5, -0.6), (0, 0), rng), k * RATE_S, np.zeros(2))
        assert not keep.any()
    (q,) = tr.people(0.3)
    assert q.static and q.speed_mps < 0.15


def test_nan_points_and_stamps_are_ignored():
    rng = np.random.default_rng(4)
    clean, dirty = PeopleTracker(), PeopleTracker()
    for k in range(12):
        t = k * RATE_S
        pts = _person_points((2.0 + 0.5 * t, 0.0), 0.0, (0, 0), rng)
        bad = np.vstack([pts, [[np.nan, 1.0], [np.inf, np.nan]]])
        keep_clean = clean.update(pts, t, np.zeros(2))
        keep_dirty = dirty.update(bad, t, np.zeros(2))
        assert not keep_dirty[-2:].any() and (keep_dirty[:-2] == keep_clean).all()
        dirty.update(bad, math.nan, np.zeros(2))  # a NaN stamp: nothing happens
        dirty.update(np.full((5, 2), np.nan), t, np.array([np.nan, np.nan]))  # all NaN
    (a,), (b,) = clean.people(1.1), dirty.people(1.1)
    assert (a.x, a.y, a.vx, a.vy) == pytest.approx((b.x, b.y, b.vx, b.vy), abs=1e-9)


def test_predicted_person_contract():
    q = PredictedPerson(5, 1.0, 2.0, 0.5, 0.0, 0.25, 10.0, 0.05, 0.5, 2.0, sigma_max_m=0.2)
    assert q.sigma_m(-1.0) == pytest.approx(0.05) and q.sigma_m(1.0) == pytest.approx(0.2)
    assert q.at(2.0) == pytest.approx((2.0, 2.0, 0.25 + 2.0 * 0.2))
    assert q.speed_mps == pytest.approx(0.5) and not q.static
