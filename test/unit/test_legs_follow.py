"""Issue 12 item 3: a track that does not follow the handle is let go, and its spot is not
locked again (Willow seed 11, goal 15: after a loss in a turn the tracker locked a table leg
0.44 m from the handle; the base crept on below the static map's 0.3 m/s, then stood with
alpha_B ~ 0: a 120 s stall)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.legs.rejection import FollowCheck, StaticMap
from adaptive_guide.legs.synthetic import Scene, guided_walk, track_walk
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
# the rule off (a handle travel no walk reaches): the tracker before it
NO_FOLLOW = dataclasses.replace(P, follow_min_handle_travel_m=1e3)
CREEP_MPS = 0.15  # the base's speed after the loss [m/s] (seed 11: 0.15-0.2 m/s), < 0.3 m/s
STOP_S = 7.0  # then it stands (alpha_B ~ 0 from a Sigma_H on the post) [s]
HIDDEN = (1.0, 3.0)  # the person is not seen (behind the arm, at a grazing angle) [s]


def creep(t: float) -> tuple[float, float]:
    return (CREEP_MPS, 0.0) if t < STOP_S else (0.0, 0.0)


FRAMES = guided_walk(creep, 14.0, 0.02, response_s=1.0, speed_mps=1.0)
# a post (a table leg, 0.1 m wide) 0.4 m beside the handle where the base is when the person
# is lost (t = 2 s): the only leg-like thing in reach then
_F2 = FRAMES[100]
POST = np.array(_F2.base.transform_point(_F2.handle_base[0] + 0.05, 0.4))


def post_walk(params):
    """(outputs, per scan: the pose's distance to the post and to the person [m] or None, log)"""
    sc = Scene(circles=[(float(POST[0]), float(POST[1]), 0.05)])
    info: list[str] = []
    tr = LegsTracker(params, info=info.append, warn=info.append)
    res = track_walk(tr, FRAMES, scene_extra=sc, every=2,
                     hidden=lambda t: HIDDEN[0] <= t < HIDDEN[1])  # fmt: skip
    d_post, d_person = [], []
    for o, fr in zip(res.outputs, res.frames, strict=True):
        if o.person_xy is None:
            d_post.append(None)
            d_person.append(None)
            continue
        est = np.array(fr.base.transform_point(*o.person_xy))
        d_post.append(float(np.hypot(*(est - POST))))
        d_person.append(float(np.hypot(*(est - fr.person_xy))))
    return res, d_post, d_person, info


def on_post(d_post, d_person) -> list[bool]:
    return [a is not None and a < 0.1 and b > 0.3 for a, b in zip(d_post, d_person, strict=True)]


def test_without_the_rule_the_post_is_held_and_the_person_never_found():
    """The bug: the coasting track goes onto the post and stays there for seconds; the person
    comes back beside it, and the track, half on the post, never returns to them (seed 11:
    Sigma_H there gave alpha_B ~ 0, and the base stood for good)."""
    res, d_post, d_person, _ = post_walk(NO_FOLLOW)
    on = on_post(d_post, d_person)
    t = np.array([fr.t_s for fr in res.frames])
    assert sum(on) * 0.04 > 3.5  # [s] (a scan every 0.04 s)
    late = [d_person[k] for k in np.flatnonzero(t > STOP_S)]
    assert None not in late and min(late) > 0.2  # to the end, the base still


def test_a_track_that_does_not_follow_the_handle_is_let_go_and_the_person_found():
    res, d_post, d_person, info = post_walk(P)
    on = on_post(d_post, d_person)
    t = np.array([fr.t_s for fr in res.frames])
    assert any(on)  # the same false lock (the rule is not at the lock)
    first = t[on.index(True)]
    last = t[len(on) - 1 - on[::-1].index(True)]
    # let go once the handle went 0.5 m at 0.15 m/s (3.3 s), a few scans after
    assert last - first <= P.follow_min_handle_travel_m / CREEP_MPS + 0.3
    assert any("not holding it" in m for m in info)
    # then the person, standing behind the handle, is tracked to the end; the post never again
    after = np.flatnonzero(t > last + 0.5)
    assert len(after) > 100
    assert not any(on[k] for k in after)
    errs = [d_person[k] for k in after]
    assert None not in errs and max(errs) < 0.15
    assert res.outputs[-1].status == Status.TRACKING


def test_a_guided_walk_with_stops_is_never_let_go_by_the_rule():
    """The person holds the handle while the base drives, stops for 3 s and drives on (the
    person waits with it): the rule never fires."""

    def go_stop(t: float) -> tuple[float, float]:
        return (0.0, 0.0) if 4.0 <= t < 7.0 else (0.5, 0.0)

    frames = guided_walk(go_stop, 12.0, 0.02, response_s=1.0, speed_mps=1.0)
    info: list[str] = []
    tr = LegsTracker(P, info=info.append, warn=info.append)
    res = track_walk(tr, frames, every=2)
    assert not any("not holding it" in m for m in info)
    assert all(o.status == Status.TRACKING for o in res.outputs[5:])


# ---------------------------------------------------------------- the rule on its own
def test_follow_check_fires_when_the_handle_leaves_a_still_track():
    fc = FollowCheck(window_s=4.0, min_handle_travel_m=0.5, max_track_motion_m=0.1)
    fired = []
    for k in range(200):  # 20 Hz, 10 s: the handle at 0.15 m/s, the track still (+- 1 cm)
        t = 0.05 * k
        jitter = 0.01 * math.sin(7.0 * t)
        fired.append(fc.no_follow(t, np.array([1.0 + jitter, 0.4]), np.array([0.15 * t, 0.0])))
    k0 = fired.index(True)
    assert 0.15 * 0.05 * k0 == np.clip(0.15 * 0.05 * k0, 0.5, 0.52)  # at 0.5 m of travel
    assert all(fired[k0:])


def test_follow_check_keeps_a_track_that_moves_with_the_handle_or_a_short_brake():
    fc = FollowCheck(window_s=4.0, min_handle_travel_m=0.5, max_track_motion_m=0.1)
    for k in range(200):  # walking with the handle at 0.5 m/s
        t = 0.05 * k
        assert not fc.no_follow(t, np.array([0.5 * t - 0.5, 0.0]), np.array([0.5 * t, 0.0]))
    fc.reset()
    for k in range(200):  # the person stops; the base brakes from 0.4 m/s at 1.5 m/s^2
        t = 0.05 * k
        s = 0.4 * min(t, 0.27) - 0.75 * min(t, 0.27) ** 2  # 0.05 m, then still
        assert not fc.no_follow(t, np.array([-0.5, 0.0]), np.array([s, 0.0]))
    fc.reset()
    for k in range(200):  # the track moved 0.15 m (a step) while the handle went 0.6 m
        t = 0.05 * k
        assert not fc.no_follow(t, np.array([0.015 * t, 0.0]), np.array([0.06 * t, 0.0]))


def test_static_map_remembers_a_spot_for_memory_s():
    sm = StaticMap(window_s=2.0, cell_m=0.08, base_motion_m=0.6, memory_s=30.0)
    sm.remember(5.0, np.array([1.0, 0.4]), 0.1)
    pts = np.array([[1.0, 0.4], [1.08, 0.4], [1.0, 0.62], [1.3, 0.4]])  # 0, 0.08, 0.22, 0.3 m
    # a standing base: only the memory marks points
    assert sm.update(6.0, np.zeros(2), pts, "rear").tolist() == [True, True, False, False]
    assert sm.update(36.0, np.zeros(2), pts, "rear").tolist() == [False] * 4  # forgotten
