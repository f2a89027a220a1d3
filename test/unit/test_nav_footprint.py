"""The guided system's footprint: trailing handle/person points as Algorithm 1 picks them, the
clearance against a brute-force geometric reference, and planned paths that keep the whole
footprint (base, arm, person) clear, checked independently of the planner's own check."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from adaptive_guide.navigation.footprint import GuidedFootprint, path_headings, resample_path
from adaptive_guide.navigation.map_io import corridor_two_turns_map, map_from_geometry
from adaptive_guide.navigation.planner import NavigationPlanner

SP = 0.05


def test_trailing_points_on_a_straight_and_an_l_path():
    fp = GuidedFootprint()
    xy = resample_path(np.array([[0.0, 0.0], [5.0, 0.0]]), SP)
    ext, hi, qi = fp.trailing_indices(xy, 0.0, SP)
    i = 60  # x = 3.0
    assert ext[hi[i], 0] == pytest.approx(3.0 - 0.80, abs=1e-9)
    assert ext[qi[i], 0] == pytest.approx(3.0 - 0.80 - 0.40, abs=1e-9)
    # before the path's start the points lie on the straight tail behind the start pose
    assert ext[hi[0], 0] == pytest.approx(-0.80, abs=1e-9)
    # an L: the handle is the first earlier point at Euclidean distance >= D2 (Alg. 1 line 8)
    xy = resample_path(np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]]), SP)
    ext, hi, qi = fp.trailing_indices(xy, 0.0, SP)
    i = len(xy) - 50  # on the second leg, 0.5 m after the corner
    n_tail = len(ext) - len(xy)
    d = np.linalg.norm(ext[hi[i]] - xy[i])
    d_next = np.linalg.norm(ext[hi[i] + 1] - xy[i])
    assert d >= 0.80 > d_next
    assert hi[i] - n_tail < i - 16  # the chord is shorter than the arc: further back than 0.8 m


def _brute_clearance(fp: GuidedFootprint, pose, handle, person, pts):
    """Signed distances of obstacle points to the three parts, by dense sampling."""
    x, y, th = pose
    c, s = math.cos(th), math.sin(th)
    L, W = fp.half_length_m, fp.half_width_m
    t = np.linspace(-1, 1, 401)
    edges = np.vstack(
        [
            np.column_stack([t * L, np.full_like(t, W)]),
            np.column_stack([t * L, np.full_like(t, -W)]),
            np.column_stack([np.full_like(t, L), t * W]),
            np.column_stack([np.full_like(t, -L), t * W]),
        ]
    )
    world = np.column_stack(
        [x + c * edges[:, 0] - s * edges[:, 1], y + s * edges[:, 0] + c * edges[:, 1]]
    )
    d_edge = np.min(np.linalg.norm(pts[:, None, :] - world[None], axis=2), axis=1)
    lx = c * (pts[:, 0] - x) + s * (pts[:, 1] - y)
    ly = -s * (pts[:, 0] - x) + c * (pts[:, 1] - y)
    inside = (np.abs(lx) < L) & (np.abs(ly) < W)
    base = np.where(inside, -d_edge, d_edge)
    mount = np.array([x, y]) + fp.p.arm_mount_x_m * np.array([c, s])
    u = np.linspace(0, 1, 1001)
    seg = mount + u[:, None] * (handle - mount)
    arm = np.min(np.linalg.norm(pts[:, None, :] - seg[None], axis=2), axis=1) - fp.arm_radius_m
    per = np.linalg.norm(pts - person, axis=1) - fp.person_radius_m
    return base.min(), arm.min(), per.min()


def test_clearance_matches_a_brute_force_reference():
    rng = np.random.default_rng(3)
    fp = GuidedFootprint()
    xy = resample_path(np.array([[0.0, 0.0], [2.5, 0.0], [2.5, 2.5], [4.0, 3.0]]), SP)
    poses = np.column_stack([xy, path_headings(xy, 0.3, SP)])
    pts = rng.uniform([-1.0, -1.5], [4.5, 4.0], size=(300, 2))
    tree = cKDTree(pts)
    total, base, arm, per = fp.clearance(poses, tree, SP, reach_m=10.0, parts=True)
    ext, hi, qi = fp.trailing_indices(xy, poses[0, 2], SP)
    for i in rng.choice(len(poses), 12, replace=False):
        b, a, q = _brute_clearance(fp, poses[i], ext[hi[i]], ext[qi[i]], pts)
        assert base[i] == pytest.approx(b, abs=2e-3)
        assert arm[i] == pytest.approx(a, abs=2e-3)
        assert per[i] == pytest.approx(q, abs=1e-9)
        assert total[i] == pytest.approx(min(b, a, q), abs=2e-3)


def _independent_check(planner: NavigationPlanner, poses: np.ndarray) -> int:
    """Count poses whose footprint contains a lethal cell centre (brute force, no KD-tree)."""
    cm = planner.costmap
    fp = planner.fp
    rows, cols = np.nonzero(cm.cost == 254)
    obs = cm.cell_to_world(np.column_stack([cols, rows]))
    ext, hi, qi = fp.trailing_indices(poses[:, :2], poses[0, 2], SP)
    n_tail = len(ext) - len(poses)
    bad = 0
    for i in range(1, len(poses)):
        x, y, th = poses[i]
        near = obs[np.linalg.norm(obs - [x, y], axis=1) < 3.0]
        c, s = math.cos(th), math.sin(th)
        lx = c * (near[:, 0] - x) + s * (near[:, 1] - y)
        ly = -s * (near[:, 0] - x) + c * (near[:, 1] - y)
        hit = np.any((np.abs(lx) <= fp.half_length_m) & (np.abs(ly) <= fp.half_width_m))
        if hi[i] >= n_tail:  # arm and person once they trail on the plan itself
            a = np.array([x, y]) + fp.p.arm_mount_x_m * np.array([c, s])
            b = ext[hi[i]]
            t = np.clip(((near - a) @ (b - a)) / max((b - a) @ (b - a), 1e-12), 0, 1)
            hit |= np.any(
                np.linalg.norm(near - (a + t[:, None] * (b - a)), axis=1) <= fp.arm_radius_m
            )
        if qi[i] >= n_tail:
            hit |= np.any(np.linalg.norm(near - ext[qi[i]], axis=1) <= fp.person_radius_m)
        bad += int(hit)
    return bad


def test_paths_keep_the_whole_footprint_clear():
    rng = np.random.default_rng(11)
    maps = [corridor_two_turns_map()]
    walls = [(-1, -3, 11, -3, 0.1), (11, -3, 11, 5, 0.1), (11, 5, -1, 5, 0.1), (-1, 5, -1, -3, 0.1)]
    for _ in range(2):
        boxes = [
            (
                rng.uniform(2, 8),
                rng.uniform(-2, 4),
                rng.uniform(0.3, 1.2),
                rng.uniform(0.3, 1.2),
                rng.uniform(0, math.pi),
            )
            for _ in range(10)
        ]
        maps.append(map_from_geometry(walls, boxes))
    goals = [
        ((0.0, 0.0, 0.0), (14.0, 6.0)),
        ((0.0, 1.0, 0.0), (10.0, 1.0)),
        ((0.0, 1.0, 0.0), (10.0, 1.0)),
    ]
    checked = 0
    for m, (start, goal) in zip(maps, goals, strict=True):
        planner = NavigationPlanner()
        planner.set_map(m)
        status, _ = planner.set_goal(0.0, goal[0], goal[1], 0.0)
        if status != 1:
            continue  # a random box on the goal
        poses = planner._plan_global(np.array(start))
        assert np.linalg.norm(poses[-1, :2] - goal) < 1e-9
        assert _independent_check(planner, poses) == 0
        checked += 1
    assert checked >= 2
