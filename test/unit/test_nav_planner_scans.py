"""The planner feeds the people tracker scan by scan (issue 11, the ROS lane's "no hold before
the contact"): a node whose cycles lag under load receives many scans per cycle; merged under
one stamp, a walking leg's points smeared over the scans' time span (12 scans at 25 Hz: 0.48 m
at 1 m/s, wider than a leg) and the person vanished. Per scan, a 1 m/s pedestrian with the
emulator's gait stays one person with the right velocity whether 1, 5 or 12 scans arrive per
cycle, and is not marked in the costmap; the costmap traces each laser's newest scan; a scan
delivered out of sequence (the other laser's, late) is used at its own stamp and starts
nobody."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.emulator.pedestrian import Pedestrian
from adaptive_guide.navigation.costmap import LETHAL
from adaptive_guide.navigation.map_io import map_from_geometry
from adaptive_guide.navigation.people import PeopleTracker
from adaptive_guide.navigation.planner import NavigationPlanner

SCAN_RATE_HZ = 25.0  # the emulator's lasers (config/emulator.yaml lidar.rate_hz)
FOV_RAD = math.radians(270.0)
INC_RAD = math.radians(0.5)
N_RAYS = int(round(FOV_RAD / INC_RAD)) + 1
LEG_R = 0.055  # [m] the emulator's pedestrian leg radius
RANGE_NOISE_M = 0.015  # config/emulator.yaml lidar.noise_sigma_m


def _ranges(sensor: np.ndarray, yaw: float, legs, rng) -> np.ndarray:
    """A laser at ``sensor`` facing ``yaw`` [rad]: ranges [m] to the leg circles (inf: none)."""
    a = yaw - FOV_RAD / 2 + INC_RAD * np.arange(N_RAYS)
    d = np.column_stack([np.cos(a), np.sin(a)])
    out = np.full(N_RAYS, np.inf)
    for c in legs:
        oc = np.asarray(c, float) - sensor
        b = d @ oc
        disc = b * b - (oc @ oc - LEG_R**2)
        t = b - np.sqrt(np.maximum(disc, 0.0))
        hit = (disc >= 0) & (t > 0) & (t < out)
        out[hit] = t[hit]
    fin = np.isfinite(out)
    out[fin] += rng.normal(0.0, RANGE_NOISE_M, int(fin.sum()))
    return out


def _hall_planner() -> NavigationPlanner:
    """An empty 20 m x 8 m hall (walls only at its edges) around the robot at the origin."""
    walls = [(-5.0, -4.0, 15.0, -4.0, 0.1), (-5.0, 4.0, 15.0, 4.0, 0.1)]
    p = NavigationPlanner()
    p.set_map(map_from_geometry(walls, []))
    return p


def _walk(scans_per_cycle: int, seed: int = 0, t_end_s: float = 5.5):
    """A pedestrian walking head-on at 1 m/s, 0.3 m off the robot's line, from 7 m ahead; the
    robot stands at the origin, its front laser at x = 0.4 m. The planner's cycle comes once
    every ``scans_per_cycle`` scans. Returns per cycle (time, [(id, x, y, vx, vy)] of the moving
    people) and the pedestrian."""
    rng = np.random.default_rng(seed)
    p = _hall_planner()
    ped = Pedestrian([(7.0, 0.3), (-8.0, 0.3)], 1.0)
    robot = np.zeros(3)
    sensor = np.array([0.4, 0.0])
    out = []
    for i in range(int(t_end_s * SCAN_RATE_HZ)):
        t = i / SCAN_RATE_HZ
        rng_m = _ranges(sensor, 0.0, ped.legs(t), rng)
        p.add_scan(t, (*sensor, 0.0), rng_m, -FOV_RAD / 2, INC_RAD, 0.05, 30.0, "front_laser")
        if (i + 1) % scans_per_cycle == 0:
            p.step(t, robot, np.zeros(3))
            people = [(q.id, q.x, q.y, q.vx, q.vy) for q in p.people(t) if not q.static]
            out.append((t, people))
    return out, ped, p


@pytest.mark.parametrize("scans_per_cycle", [1, 5, 12])
def test_a_walking_person_stays_one_person_with_his_velocity_whatever_the_scans_per_cycle(
    scans_per_cycle,
):
    cycles, ped, p = _walk(scans_per_cycle)
    # confirmed within the first second, then listed in every cycle
    after = [(t, people) for t, people in cycles if t >= 1.0]
    assert all(len(people) == 1 for _, people in after), [len(q) for _, q in after]
    ids = {q[0] for _, people in after for q in people}
    assert len(ids) == 1
    worst_v, worst_x = 0.0, 0.0
    for t, people in after:
        x, y, h, v = ped.state(t)
        _, qx, qy, qvx, qvy = people[0]
        worst_v = max(worst_v, math.hypot(qvx - v * math.cos(h), qvy - v * math.sin(h)))
        worst_x = max(worst_x, math.hypot(qx - x, qy - y))
    assert worst_v < 0.1, worst_v  # [m/s] (measured 0.03-0.04)
    assert worst_x < 0.15, worst_x  # [m] the legs' mean swings with the gait
    # a moving person is predicted, not marked: no lethal cell within 0.3 m of his last 3 s
    cm = p.costmap
    ys, xs = np.nonzero(cm.cost == LETHAL)
    r = cm.resolution_m
    cells = np.column_stack([xs, ys]) * r + [cm.origin_x_m, cm.origin_y_m] + r / 2
    t_end = cycles[-1][0]
    track = np.array([ped.state(t)[:2] for t in np.arange(t_end - 3.0, t_end, 0.1)])
    near = np.hypot(*(cells[:, None, :] - track[None, :, :]).transpose(2, 0, 1)).min(axis=1)
    assert int((near < 0.3).sum()) == 0


def test_the_costmap_traces_each_lasers_newest_scan_the_tracker_every_scan():
    """12 scans of each of two lasers in one cycle: the tracker takes all 24, the costmap's
    ray tracing (5-15 ms a scan) the newest of each laser; a box seen only in those is marked,
    one seen only in an older scan is not (the newer rays clear its place anyway)."""
    p = _hall_planner()
    calls = {"trace": 0, "track": 0}
    trace, track = p.costmap.update_scan, p.tracker.update

    def counted_trace(*a, **k):
        calls["trace"] += 1
        return trace(*a, **k)

    def counted_track(*a, **k):
        calls["track"] += 1
        return track(*a, **k)

    p.costmap.update_scan, p.tracker.update = counted_trace, counted_track
    rng = np.random.default_rng(7)
    front, rear = np.array([0.4, 0.0]), np.array([-0.4, 0.0])
    for i in range(12):
        t = i / SCAN_RATE_HZ
        old_box = [(3.0, 2.0)] if i == 0 else []  # a 0.11 m post seen in the first scan only
        new_box = [(3.0, -2.0)] if i == 11 else []
        r = _ranges(front, 0.0, old_box + new_box, rng)
        p.add_scan(t, (*front, 0.0), r, -FOV_RAD / 2, INC_RAD, 0.05, 30.0, "front_laser")
        r = _ranges(rear, math.pi, [], rng)
        p.add_scan(t, (*rear, math.pi), r, -FOV_RAD / 2, INC_RAD, 0.05, 30.0, "rear_laser")
    p.step(11 / SCAN_RATE_HZ, np.zeros(3), np.zeros(3))
    assert calls == {"trace": 2, "track": 24}
    cm = p.costmap

    def marked(xy):
        c = cm.world_to_cell(np.array([xy]))[0]
        return bool(cm.marks[c[1], c[0]])

    assert marked((3.0 - LEG_R, -2.0)) and not marked((3.0 - LEG_R, 2.0))


def test_merged_scans_would_smear_the_legs_past_the_leg_width():
    """Why: the 12 scans' points of one leg under one stamp are wider than leg_max_width_m."""
    rng = np.random.default_rng(3)
    ped = Pedestrian([(7.0, 0.3), (-8.0, 0.3)], 1.0)
    sensor = np.array([0.4, 0.0])
    pts = []
    for i in range(12):
        t = 2.0 + i / SCAN_RATE_HZ
        r = _ranges(sensor, 0.0, ped.legs(t), rng)
        a = -FOV_RAD / 2 + INC_RAD * np.arange(N_RAYS)
        ok = np.isfinite(r)
        pts.append(sensor + np.column_stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])]))
    tr = PeopleTracker()
    legs = tr._legs(np.vstack(pts), sensor)
    assert len(legs.xy) == 0  # no leg-sized cluster left: the person is structure
    one = tr._legs(pts[0], sensor)
    assert len(one.xy) >= 1


def _late_feed(shift: bool):
    """Two lasers at 25 Hz, the second's scans delivered 0.2 s late (out of sequence), both
    seeing a 1 m/s walker. ``shift`` False: the late scan's legs are fed as if seen now (what
    an in-sequence-only tracker would do)."""
    rng = np.random.default_rng(5)
    tr = PeopleTracker()
    ped = Pedestrian([(-3.0, 2.0), (9.0, 2.0)], 1.0)
    sensor = np.array([0.0, 0.0])
    late_s = 0.2
    worst_v = worst_x = 0.0
    for i in range(int(4.0 * SCAN_RATE_HZ)):
        t = i / SCAN_RATE_HZ

        def pts(ts):
            r = _ranges(sensor, math.pi / 2, ped.legs(ts), rng)
            a = math.pi / 2 - FOV_RAD / 2 + INC_RAD * np.arange(N_RAYS)
            ok = np.isfinite(r)
            return sensor + np.column_stack([r[ok] * np.cos(a[ok]), r[ok] * np.sin(a[ok])])

        tr.update(pts(t), t, sensor)
        if t >= late_s:
            tr.update(pts(t - late_s), t - late_s if shift else t, sensor)
        if t >= 1.5:
            (q,) = [q for q in tr.people(t) if not q.static]
            worst_v = max(worst_v, math.hypot(q.vx - 1.0, q.vy))
            x, y, _, _ = ped.state(t)
            worst_x = max(worst_x, math.hypot(q.x - x, q.y - y))
    return tr, worst_v, worst_x


def test_a_late_scan_is_used_at_its_own_stamp_and_starts_nobody():
    tr, worst_v, worst_x = _late_feed(shift=True)
    assert len(tr.people_tracks) == 1 and tr.people_tracks[0].id == 0
    assert worst_v < 0.1, worst_v
    # fed as if seen now, the late legs (0.2 m behind him) pull the estimate back
    _, _, worst_x_now = _late_feed(shift=False)
    assert worst_x < 0.1 < worst_x_now, (worst_x, worst_x_now)
    # a late scan with somebody new in it: nobody is started
    before = len(tr.people_tracks)
    tr.update(np.array([[5.0, -3.0], [5.02, -3.01], [5.2, -3.0], [5.22, -2.99]]), 0.5, None)
    assert len(tr.people_tracks) == before
