"""The legs tracker on the emulator's scans (PyBullet DIRECT) while the robot drives: the
blindfolded walker holding the handle against the emulator's ground truth (the walker's pelvis,
what /ground_truth/human_pose publishes), a pedestrian crossing behind, a walker letting go, and
a square patrol's 90 deg in-place turns (issue 12: lost for good before). The tracker gets the
base's pose in odom and the handle's place in base_link with every scan, as the node reads them
from tf (odom -> base_link, base_link -> ee_link).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.emulator import Emulator, EmulatorParams
from adaptive_guide.geometry import Pose2D
from adaptive_guide.legs import LegsTracker, LegsTrackerParams, Status
from adaptive_guide.params import load_yaml
from adaptive_guide.robot_description import PACKAGE_ROOT

pytestmark = pytest.mark.sim

P = load_yaml(LegsTrackerParams, PACKAGE_ROOT / "config" / "legs_tracker.yaml")
CHUNK_S = 0.02  # the two scanners at 25 Hz, half a period apart: one scan per chunk


def run(bullet, scenario: str, subject: int, duration_s: float, cmd, let_go_s: float = math.inf):
    """Drive with cmd(t) -> (vx, vy, wz); per chunk: (t, status, estimate, truth) in base_link."""
    _, cid = bullet
    emu = Emulator(cid, EmulatorParams(), scenario=scenario, subject_id=subject, seed=0)
    lasers = {k: f.planar() for k, f in emu.static_frames().items()}
    info: list[str] = []
    tracker = LegsTracker(P, info=info.append)
    rows = []
    out = None
    nearest_other = math.inf  # closest approach of a pedestrian to the walker [m]
    while emu.time < duration_s:
        if emu.time >= let_go_s and emu.walker.holding:
            emu.walker.let_go()  # the hand leaves the handle; the walker stands
        for s in emu.step(CHUNK_S, cmd_vel=cmd(emu.time)):
            base = Pose2D(*emu.base_pose())
            handle = base.inverse().transform_point(*emu.ee_position_odom()[:2])
            out = tracker.process_scan(
                s.stamp_s, s.ranges, s.angle_min, s.angle_increment, s.range_min, s.range_max,
                lasers[s.frame_id], source=s.frame_id, base_in_odom=base,
                handle_xy=np.array(handle),
            )  # fmt: skip
        bx, by, byaw = emu.base_pose()
        hx, hy, _ = emu.human_pose()
        c, sn = math.cos(byaw), math.sin(byaw)
        truth = np.array([c * (hx - bx) + sn * (hy - by), -sn * (hx - bx) + c * (hy - by)])
        for ped, _ in emu.pedestrians:
            px, py = ped.state(emu.time)[:2]
            nearest_other = min(nearest_other, math.hypot(px - hx, py - hy))
        if out is not None:
            rows.append((emu.time, out.status, out.person_xy, truth))
    run.nearest_other = nearest_other
    return rows, info


def errors(rows, t_from: float = 0.5, t_to: float = math.inf) -> tuple[np.ndarray, int]:
    """Errors [m] of the published poses between the times, and the count of missing poses."""
    sel = [r for r in rows if t_from <= r[0] < t_to]
    e = np.array([np.hypot(*(r[2] - r[3])) for r in sel if r[2] is not None])
    return e, sum(r[2] is None for r in sel)


def test_walker_tracked_while_the_robot_drives_and_turns(bullet):
    def cmd(t: float) -> tuple[float, float, float]:
        return (0.5, 0.0, 0.25 * math.sin(0.4 * t)) if t > 1.0 else (0.0, 0.0, 0.0)

    rows, _ = run(bullet, "open_lab", 3, 12.0, cmd)
    e, missing = errors(rows)
    assert missing == 0
    assert e.mean() < 0.04 and e.max() < 0.10
    # the walker went beside the handle in the turns: the lock followed it there
    assert max(abs(r[3][1]) for r in rows) > 0.3


def test_pedestrian_crossing_behind_is_not_followed(bullet):
    # the robot drives through the pedestrian's crossing line at x = 5 m; timed so that the
    # pedestrian passes behind the robot, by the walker
    rows, _ = run(bullet, "crossing_pedestrian", 2, 14.0, lambda t: (0.65, 0.0, 0.0))
    assert run.nearest_other < 0.8  # it did come close
    e, missing = errors(rows)
    assert missing == 0
    assert e.max() < 0.10


def test_walker_letting_go_is_lost_once(bullet):
    rows, info = run(bullet, "open_lab", 3, 8.0, lambda t: (0.8, 0.0, 0.0), let_go_s=3.0)
    e, missing = errors(rows, 0.5, 3.0)
    assert missing == 0 and e.max() < 0.10
    statuses = [r[1] for r in rows]
    assert statuses[-1] == Status.LOST
    first = statuses.index(Status.LOST)
    # let go beyond release_radius_m around the expected place: the walker stands, the robot
    # drives on at 0.8 m/s
    assert all(r[2] is None for r in rows[first:])
    lost_at = rows[first]
    assert np.hypot(lost_at[3][0] - P.expected_person_x_m, lost_at[3][1]) > P.release_radius_m - 0.2
    assert sum("-> lost" in m for m in info) == 1


def test_square_patrol_corners_never_lose_the_walker(bullet):
    """2 s at 0.5 m/s, then 90 deg in place at 1 rad/s (the base's yaw-rate limit), repeated:
    the walker swings round beside the handle (|y| > 0.8 m in base_link, outside the window
    behind the base). Before issue 12 the tracker let go at the first corner ("left the
    region around the handle") and stayed lost while the walker held the handle."""
    period_s = 2.0 + (math.pi / 2) / 1.0

    def cmd(t: float) -> tuple[float, float, float]:
        if t < 1.0:
            return (0.0, 0.0, 0.0)
        return (0.5, 0.0, 0.0) if (t - 1.0) % period_s < 2.0 else (0.0, 0.0, 1.0)

    rows, info = run(bullet, "open_lab", 3, 16.0, cmd)
    assert max(abs(r[3][1]) for r in rows) > 0.8
    assert Status.LOST not in {r[1] for r in rows}
    e, missing = errors(rows)
    assert missing == 0
    assert e.mean() < 0.04 and e.max() < 0.3
    assert sum("lost" in m for m in info) == 0
