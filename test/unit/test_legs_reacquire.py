"""Issue 12 item 3: a base turning 90 deg in place with the person behind (the person swings
round beside the handle), lost never final (re-acquired within reach of the handle)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.legs.synthetic import guided_walk, track_walk
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import HANDLE_DISTANCE_M, PACKAGE_ROOT, PERSON_DISTANCE_M

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
# before issue 12: no handle disc, and the tracker saw the base frame only (no odometry)
OLD = dataclasses.replace(P, handle_reach_m=0.0)
W_RPS = 1.0  # config/base_admittance.yaml max yaw rate [rad/s]
DT = 0.02  # the walk's time step [s]; the two lasers scan in turn


def square(t: float) -> tuple[float, float]:
    """1 s still, then 2 s at 0.5 m/s and a 90 deg turn in place at 1 rad/s, repeated."""
    period = 2.0 + (math.pi / 2) / W_RPS
    if t < 1.0:
        return 0.0, 0.0
    return (0.5, 0.0) if (t - 1.0) % period < 2.0 else (0.0, W_RPS)


FRAMES = guided_walk(square, 16.0, DT, response_s=1.5, speed_mps=1.0)


def run(params, every: int, use_odom: bool):
    info: list[str] = []
    tr = LegsTracker(params, info=info.append, warn=info.append)
    res = track_walk(tr, FRAMES, every=every, use_odom=use_odom)
    errs = np.array(
        [np.hypot(*(o.person_xy - g)) for o, g in zip(res.outputs, res.truth_base, strict=True)
         if o.person_xy is not None]
    )  # fmt: skip
    return res, errs, info


def test_the_nominal_handle_is_the_robot_description():
    assert P.handle_x_m == pytest.approx(-HANDLE_DISTANCE_M)
    # the expected person place is behind the handle, at least D3 (0.40 m)
    assert P.handle_x_m - P.expected_person_x_m >= PERSON_DISTANCE_M


@pytest.mark.parametrize("every", [2, 5])  # both lasers 25 Hz (each 12.5 Hz) / 10 Hz in all
def test_sharp_turns_the_old_tracker_is_lost_for_good(every):
    """The bug (docs/bringup.md): in the 90 deg turns the person swings beside the handle, out
    of the fixed region behind the base; the base-frame tracker lets go and ends lost."""
    res, _, info = run(OLD, every, use_odom=False)
    truth_y = max(abs(g[1]) for g in res.truth_base)
    assert truth_y > 1.0  # the person did swing round beside the base
    st = [o.status for o in res.outputs]
    assert st.count(Status.LOST) > 0.3 * len(st)
    assert st[-1] == Status.LOST
    assert any("left the region around the handle" in m for m in info)


@pytest.mark.parametrize("every", [2, 5])
def test_sharp_turns_are_tracked_in_odom_around_the_handle(every):
    res, e, info = run(P, every, use_odom=True)
    st = [o.status for o in res.outputs]
    assert Status.LOST not in st
    assert st.count(Status.COASTING) <= 3
    assert all(o.person_xy is not None for o in res.outputs[2:])
    assert {o.track_id for o in res.outputs[2:]} == {1}  # one lock, never re-locked
    assert e.mean() < 0.03 and e.max() < 0.2
    assert sum("lost" in m for m in info) == 0


def test_at_10_hz_the_odometry_keeps_the_prediction_on_the_person():
    """Same walk, both lasers 10 Hz in all: without odometry the prediction lags the sweep of
    the person in base_link during the turns (coasting, lost); with it, it does not."""
    _, e_base, info_base = run(P, 5, use_odom=False)
    _, e_odom, _ = run(P, 5, use_odom=True)
    assert any("lost" in m for m in info_base)
    assert e_odom.mean() < 0.5 * e_base.mean()


def test_lost_is_never_final_reacquired_beside_the_handle():
    """Locked behind, then the person is hidden for 2 s (lost), then stands beside the handle,
    which the compliant arm let swing aside (tf gives its place: the emulator's sharp turn,
    handle at (-0.75, 0.6), person at (-0.45, 0.95) in base_link): outside the passthrough
    window behind the base and beyond the lock radius around the nominal expected place, but
    within reach of the handle: locked again after acquire_scans scans, a new track."""
    from adaptive_guide.legs.synthetic import FRONT_LASER, REAR_LASER, LaserModel, Scene, cast

    info: list[str] = []
    tr = LegsTracker(P, info=info.append)
    laser = LaserModel()
    beside = np.array([-0.45, 0.95])  # base_link: beside the base, 0.46 m from the handle
    handle = np.array([-0.75, 0.6])
    behind = np.array([-1.3, 0.0])
    outs = []
    for k in range(110):
        t = 0.04 * k
        scene = Scene()
        if t < 1.0:
            scene.add_person(behind)
        elif t >= 3.0:
            scene.add_person(beside, heading_rad=math.pi / 2)
        sensor = (REAR_LASER, FRONT_LASER)[k % 2]
        r = cast(scene, sensor, laser)
        outs.append(tr.process_scan(t, r, laser.angle_min_rad, laser.angle_increment_rad,
                                    laser.range_min_m, laser.range_max_m, sensor,
                                    handle_xy=handle if t >= 1.0 else None))  # fmt: skip
    st = [o.status for o in outs]
    assert Status.LOST in st
    first_beside = 75  # t = 3.0 s
    relock = next(k for k in range(first_beside, 110) if st[k] == Status.TRACKING)
    assert relock - first_beside <= P.acquire_scans + 1  # lasers in turn: one may not see
    assert np.hypot(*(outs[-1].person_xy - beside)) < 0.05
    assert {o.track_id for o in outs if o.person_xy is not None} == {1, 2}
    assert np.hypot(*(beside - [P.expected_person_x_m, P.expected_person_y_m])) > P.acquire_radius_m


def test_an_odom_gap_in_a_turn_is_bridged():
    """Odometry missing for 0.6 s in the middle of the first turn (an odom freeze: the node
    holds the last pose): the track is kept meanwhile as in the base frame and moved to the
    new pose when odometry is back, so the base's turn during the gap is no jump."""
    tr = LegsTracker(P, info=lambda m: None)
    gap = (3.4, 4.0)  # the first turn runs 3.0-4.57 s
    res = track_walk(tr, FRAMES, every=2, odom_missing=lambda t: gap[0] <= t < gap[1])
    st = [o.status for o in res.outputs]
    assert Status.LOST not in st
    assert {o.track_id for o in res.outputs[2:]} == {1}
    e = [np.hypot(*(o.person_xy - g)) for o, g in zip(res.outputs, res.truth_base, strict=True)
         if o.person_xy is not None]  # fmt: skip
    assert np.mean(e) < 0.03 and np.max(e) < 0.2
