"""Tracking scenarios on synthetic scans from our robot's rear laser: two legs, one leg hidden,
a wall with ghost legs, a second person nearby, the guided person walking away, bad values."""

from __future__ import annotations

import math

import numpy as np

from adaptive_guide.geometry import Pose2D
from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.legs.synthetic import LaserModel, Scene, cast
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
REAR = Pose2D(-0.45, -0.27, -3 * math.pi / 4)  # urdf/adaptive_guide.urdf rear_laser
LASER = LaserModel()
DT = 0.1  # 10 Hz


class Recorder:
    def __init__(self):
        self.warn: list[str] = []
        self.info: list[str] = []


def run(scene_at, n_scans: int, params=P, noise_std_m: float = 0.005, seed: int = 0):
    """scene_at(t) -> (Scene, truth Sigma_H or None); returns outputs, truths, logs."""
    rec = Recorder()
    tr = LegsTracker(params, warn=rec.warn.append, info=rec.info.append)
    rng = np.random.default_rng(seed)
    outs, truths = [], []
    for k in range(n_scans):
        t = k * DT
        scene, truth = scene_at(t)
        r = cast(scene, REAR, LASER, noise_std_m, rng)
        outs.append(
            tr.process_scan(
                t,
                r,
                LASER.angle_min_rad,
                LASER.angle_increment_rad,
                LASER.range_min_m,
                LASER.range_max_m,
                REAR,
            )
        )
        truths.append(truth)
    return outs, truths, rec, tr


def errors(outs, truths, start: int = 0) -> np.ndarray:
    return np.array(
        [np.hypot(*(o.person_xy - g)) for o, g in zip(outs[start:], truths[start:], strict=True)]
    )


def walking(t: float, centre0=(-1.4, 0.0), sway_m: float = 0.15):
    """The guided person walking behind the robot at its speed: in base_link the centre sways
    slowly, the legs swing +-0.2 m along the heading (+x) at a 1 Hz gait."""
    c = np.array([centre0[0] + 0.1 * math.sin(0.5 * t), centre0[1] + sway_m * math.sin(0.3 * t)])
    scene = Scene()
    legs = scene.add_person(c, heading_rad=0.0, phase_rad=2 * math.pi * t, stride_m=0.4)
    return scene, np.mean(legs, axis=0), legs


def test_two_legs_standing_and_walking():
    outs, truths, rec, _ = run(lambda t: walking(t)[:2], 60)
    assert outs[0].person_xy is None  # confirmation over acquire_scans = 2 scans
    assert all(o.status == Status.TRACKING for o in outs[1:])
    e = errors(outs, truths, 1)
    assert e.mean() < 0.03 and e.max() < 0.08
    assert sum(o.n_legs_seen == 2 for o in outs) >= 50
    assert all(len(o.legs_xy) == 2 for o in outs[1:])
    assert rec.warn == []


def test_one_leg_hidden_keeps_the_last_offset():
    legs = [np.array([-1.35, 0.12]), np.array([-1.45, -0.12])]

    def scene_at(t):
        s = Scene()
        hidden = 1.0 <= t < 2.0  # leg 1 hidden for 10 scans (e.g. behind a bag)
        for i, leg in enumerate(legs):
            if not (hidden and i == 1):
                s.circles.append((*leg, 0.06))
        return s, np.mean(legs, axis=0)

    outs, truths, _, _ = run(scene_at, 30)
    hidden = outs[10:20]
    assert all(o.n_legs_seen == 1 and o.status == Status.TRACKING for o in hidden)
    e = errors(outs, truths, 1)
    # the visible leg alone would be off by half the inter-leg distance, 0.13 m
    assert e.max() < 0.03
    assert all(o.n_legs_seen == 2 for o in outs[21:])


def test_wall_and_its_ghost_legs_are_ignored():
    def scene_at(t):
        scene, truth, _ = walking(t)
        scene.segments.append((-2.3, -2.0, -2.3, 2.0))  # a wall behind the person
        # ghost legs: a broken wall stretch (two leg-sized pieces) beside the handle
        scene.segments += [(-1.0, 0.85, -1.0, 0.95), (-1.2, 0.95, -1.2, 1.05)]
        return scene, truth

    outs, truths, _, _ = run(scene_at, 50)
    e = errors(outs, truths, 1)
    assert e.max() < 0.08
    # the ghost pieces are leg-like clusters, but never the person's legs
    assert any(len(o.clusters) > 2 for o in outs)
    for o in outs[1:]:
        assert all(leg[1] < 0.6 for leg in o.legs_xy)


def test_wall_alone_is_no_person():
    scene = Scene(segments=[(-2.0, -2.0, -2.0, 2.0)])
    outs, _, _, tr = run(lambda t: (scene, None), 20)
    assert all(o.person_xy is None for o in outs)
    assert tr.status == Status.SEARCHING


def test_second_person_passing_close_is_not_followed():
    def scene_at(t):
        scene, truth, _ = walking(t, sway_m=0.05)
        # another walker crossing 0.55 m behind the guided person at 1 m/s
        scene.add_person((-1.95, -1.5 + 1.0 * t), heading_rad=math.pi / 2, phase_rad=7 * t)
        return scene, truth

    outs, truths, _, _ = run(scene_at, 40)
    e = errors(outs, truths, 1)
    assert e.max() < 0.1


def test_second_person_nearer_the_expected_place_at_start_is_chosen_only_if_nearer():
    def scene_at(t):
        scene = Scene()
        legs = scene.add_person((-1.5, 0.1), heading_rad=0.0)  # the guided person
        scene.add_person((-1.6, 1.4), heading_rad=0.0)  # a bystander beside, 1.4 m away
        return scene, np.mean(legs, axis=0)

    outs, truths, _, _ = run(scene_at, 10)
    assert errors(outs, truths, 1).max() < 0.05


def test_person_walking_away_is_let_go_and_no_pose_is_published():
    def scene_at(t):
        x = -1.4 - max(0.0, t - 1.0) * 1.0  # lets go after 1 s, walks away at 1 m/s
        scene = Scene()
        legs = scene.add_person((x, 0.0), heading_rad=math.pi, phase_rad=2 * math.pi * t)
        scene.add_person((-2.4, 1.6), heading_rad=0.0)  # a bystander, out of the lock radius
        return scene, np.mean(legs, axis=0)

    outs, _, rec, tr = run(scene_at, 40)
    statuses = [o.status for o in outs]
    assert statuses[5] == Status.TRACKING
    assert tr.status == Status.LOST
    first_lost = statuses.index(Status.LOST)
    # let go once beyond release_radius_m (1.2 m from the expected place) or out of the region
    t_lost_s = first_lost * DT
    assert t_lost_s >= 1.0 + P.release_radius_m - 0.3
    assert t_lost_s <= 1.0 + P.release_radius_m + 1.2
    assert all(o.person_xy is None for o in outs[first_lost:])
    assert sum("lost" in m for m in rec.info) == 1  # one log line


def test_lost_after_the_timeout_then_reacquired():
    def scene_at(t):
        if 1.0 <= t < 3.0:  # nobody for 2 s
            return Scene(), None
        scene = Scene()
        legs = scene.add_person((-1.4, 0.0), heading_rad=0.0)
        return scene, np.mean(legs, axis=0)

    outs, _, rec, _ = run(scene_at, 40)
    st = [o.status for o in outs]
    # last seen at t = 0.9 s: a predicted pose for lost_timeout_s (1 s), then lost
    assert st[10:19] == [Status.COASTING] * 9
    assert all(o.person_xy is not None for o in outs[10:19])
    assert st[19] == Status.LOST and all(o.person_xy is None for o in outs[19:31])
    assert st[31] == Status.TRACKING  # two coherent scans after reappearing at t = 3 s
    assert sum("lost" in m for m in rec.info) == 2  # "-> lost" and "lost -> tracking"


def test_bad_scans_never_crash_and_are_logged_once():
    rec = Recorder()
    tr = LegsTracker(P, warn=rec.warn.append, info=rec.info.append)
    scene, _, _ = walking(0.0)
    good = cast(scene, REAR, LASER)
    a0, da, r0, r1 = LASER.angle_min_rad, LASER.angle_increment_rad, LASER.range_min_m, 10.0
    for rep in range(3):
        t = 0.1 * rep
        tr.process_scan(t, np.full(len(good), np.nan), a0, da, r0, r1, REAR)
        tr.process_scan(t, np.array([]), a0, da, r0, r1, REAR)
        tr.process_scan(t, good, math.nan, da, r0, r1, REAR)
        tr.process_scan(math.nan, good, a0, da, r0, r1, REAR)
        mixed = good.copy()
        mixed[::3] = np.nan
        mixed[1::7] = -np.inf
        mixed[2::11] = 1e6
        tr.process_scan(t + 0.05, mixed, a0, da, r0, r1, REAR)
        tr.process_points(t, np.array([[np.nan, 1.0], [np.inf, 0.0]]), np.zeros(2))
    tr.process_scan(0.0, good, a0, da, r0, r1, REAR)  # back in time
    tr.process_scan(0.0, good, a0, da, r0, r1, REAR)
    assert len(rec.warn) == len(set(rec.warn)) == 6  # each kind once
    out = tr.process_scan(1.0, good, a0, da, r0, r1, REAR)  # and good scans still work
    assert out.person_xy is not None


def test_a_laser_that_cannot_see_the_person_neither_confirms_nor_loses_them():
    # front_laser (front-left corner, yawed +45 deg): its 270 deg field ends short of -x
    front = Pose2D(0.45, 0.27, math.pi / 4)
    ahead = Scene(segments=[(3.0, -2.0, 3.0, 2.0)])  # it sees a wall ahead, never the person
    rec = Recorder()
    tr = LegsTracker(P, warn=rec.warn.append, info=rec.info.append)
    outs, truths = [], []
    for k in range(40):
        t = 0.05 * k
        if k % 2:
            scene, truth = Scene(), None
            r, pose = cast(ahead, front, LASER), front
        else:
            scene, truth, _ = walking(t)
            r, pose = cast(scene, REAR, LASER), REAR
        outs.append(tr.process_scan(t, r, LASER.angle_min_rad, LASER.angle_increment_rad,
                                    LASER.range_min_m, LASER.range_max_m, pose))  # fmt: skip
        truths.append(truth)
    # locked on the second rear scan although a front scan came between
    assert outs[1].person_xy is None and outs[2].status == Status.TRACKING
    assert all(o.status == Status.TRACKING for o in outs[2:])
    for o, g in zip(outs[2::2], truths[2::2], strict=True):
        assert np.hypot(*(o.person_xy - g)) < 0.08


# --------------------------------------------------------------------- the coherence gate itself
FAR_SENSOR = np.array([100.0, 0.0])  # far away on +x: the centre offset keeps its direction


def leg_arc(centre, radius_m: float = 0.06, n: int = 9) -> np.ndarray:
    """Points on the half of a leg's circle that faces FAR_SENSOR (+x), as a laser sees it."""
    a = np.radians(np.linspace(-80.0, 80.0, n))
    return np.column_stack((centre[0] + radius_m * np.cos(a), centre[1] + radius_m * np.sin(a)))


def jump_after_lock(jump_m: float, params=P):
    """A person standing at the expected place (legs at y = +-0.1 m), locked, then both legs
    jump by jump_m along -x (away from the sensor) between two scans 0.1 s apart. Returns the
    output of the scan after the jump, the legs before it and the expected legs after it."""
    tr = LegsTracker(params, warn=lambda m: None, info=lambda m: None)
    before = np.array([[-1.4, 0.1], [-1.4, -0.1]])
    for k in range(5):
        out = tr.process_points(k * DT, np.vstack([leg_arc(c) for c in before]), FAR_SENSOR)
    assert out.status == Status.TRACKING and out.n_legs_seen == 2
    legs_before = np.array(out.legs_xy)
    after = before - (jump_m, 0.0)
    out = tr.process_points(5 * DT, np.vstack([leg_arc(c) for c in after]), FAR_SENSOR)
    return out, legs_before, legs_before - (jump_m, 0.0)


def test_coherence_gate_accepts_a_jump_just_below_the_threshold():
    assert P.coherence_threshold_m == 0.2  # paper Sec. II-D
    out, _, expected = jump_after_lock(0.19)
    assert out.status == Status.TRACKING and out.n_legs_seen == 2
    # the new centroids are associated, each to its leg (measured jump = 0.19 m within 1e-6)
    assert np.abs(np.array(out.legs_xy) - expected).max() < 1e-6
    assert out.person_xy[0] < -1.4 - 0.05  # the filter moved towards the new place


def test_coherence_gate_rejects_a_jump_just_above_the_threshold():
    out, before, _ = jump_after_lock(0.21)
    # neither leg nor any person-level hypothesis (pair mean 0.21 m off) is within 0.2 m:
    # nothing is associated, the tracker coasts on its prediction (the person stood still)
    assert out.status == Status.COASTING and out.n_legs_seen == 0
    assert np.abs(np.array(out.legs_xy) - before).max() < 1e-9
    assert np.hypot(*(out.person_xy - before.mean(0))) < 1e-9


def test_coherence_gate_is_the_parameter():
    import dataclasses

    wide = dataclasses.replace(P, coherence_threshold_m=0.25)
    out, _, expected = jump_after_lock(0.21, wide)
    assert out.n_legs_seen == 2 and np.abs(np.array(out.legs_xy) - expected).max() < 1e-6
    narrow = dataclasses.replace(P, coherence_threshold_m=0.15)
    out, _, _ = jump_after_lock(0.19, narrow)
    assert out.n_legs_seen == 0 and out.status == Status.COASTING


def test_a_person_pressed_against_the_rear_is_searched_outside_the_chassis_box():
    """After a turn the person can stand 0.55-0.65 m behind the base centre: inside the
    passthrough's 0.65 m minimum range, but within reach of the handle and outside the chassis
    (the 2.4 m corridor stall of issue 11: the tracker lost her there and the base held)."""
    from dataclasses import replace

    from adaptive_guide import robot_description as rd

    cfg = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
    assert cfg.exclude_chassis_box and cfg.roi_min_range_m > 0.6
    rear = 0.5 * rd.BASE_LENGTH_M
    pts = np.array([
        [-(rear + 0.06), 0.05],  # a leg 6 cm behind the rear edge (0.55 m from the centre)
        [-(rear + 0.01), 0.0],  # within the 3 cm margin: the chassis
        [-0.3, 0.0],  # inside the base
        [-1.3, 0.0],  # the usual place, in the passthrough window
    ])  # fmt: skip
    box = LegsTracker(cfg)._region(pts)
    circle = LegsTracker(replace(cfg, exclude_chassis_box=False))._region(pts)
    assert box.tolist() == [True, False, False, True]
    assert circle.tolist() == [False, False, False, True]  # the old rule: not searched
