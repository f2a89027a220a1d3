"""The validation study's predefined trajectory (X_B_targets with rounded 90 deg turns)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.experiments.config import load_experiment_params
from adaptive_guide.experiments.trajectory import path_length_m, predefined_targets, rounded_path


def test_a_90_degree_corner_becomes_an_arc_of_the_radius():
    pts = rounded_path([[0, 0], [4, 0], [4, 3]], radius_m=1.0, step_m=0.01)
    # the arc's centre is (3, 1): every point between the tangent points is 1 m from it
    on_arc = (pts[:, 0] > 3.0 + 1e-9) & (pts[:, 1] < 1.0 - 1e-9)
    r = np.hypot(pts[on_arc, 0] - 3.0, pts[on_arc, 1] - 1.0)
    assert on_arc.sum() > 50
    assert r == pytest.approx(1.0, abs=1e-9)
    # the corner itself is cut by r (sqrt 2 - 1)
    assert np.min(np.hypot(pts[:, 0] - 4.0, pts[:, 1])) == pytest.approx(math.sqrt(2) - 1, abs=1e-3)


def test_targets_are_evenly_spaced_with_tangent_yaw():
    t = predefined_targets([[0, 0], [4, 0], [4, 3], [9, 3]], 1.0, 0.1)
    xy = np.array([(p.x, p.y) for p in t])
    step = np.linalg.norm(np.diff(xy, axis=0), axis=1)
    assert step[:-1] == pytest.approx(0.1, abs=2e-3)  # chords of a 1 m arc are a hair short
    assert t[0].yaw == pytest.approx(0.0) and t[-1].yaw == pytest.approx(0.0)
    mid = [p for p in t if abs(p.x - 4.0) < 1e-6 and 1.1 < p.y < 1.85]
    assert mid and all(p.yaw == pytest.approx(math.pi / 2) for p in mid)
    # length: 4 + 3 + 5 minus 2 (2 r - pi r / 2) for the two fillets
    assert path_length_m(t) == pytest.approx(12.0 - 2 * (2.0 - math.pi / 2), abs=0.02)
    assert (t[-1].x, t[-1].y) == (9.0, 3.0)


def test_a_fillet_too_big_for_its_segments_is_shrunk():
    pts = rounded_path([[0, 0], [0.5, 0], [0.5, 0.5]], radius_m=5.0)
    assert np.all(np.isfinite(pts))
    assert pts[0] == pytest.approx([0, 0]) and pts[-1] == pytest.approx([0.5, 0.5])
    with pytest.raises(ValueError):
        rounded_path([[0, 0]], 1.0)


def test_the_config_file_loads_and_its_trajectory_fits_the_room():
    from adaptive_guide.emulator import load_scenario

    p = load_experiment_params()
    v = p.validation
    assert v.conditions == ["adaptive", "baseline"] and len(v.subjects) == 12
    scn = load_scenario(v.scenario)
    xs = [w.x0_m for w in scn.walls] + [w.x1_m for w in scn.walls]
    ys = [w.y0_m for w in scn.walls] + [w.y1_m for w in scn.walls]
    for wp in (v.waypoints_m, p.short_waypoints_m):
        for x, y in wp:  # 1 m of room around the base on each side
            assert min(xs) + 1.0 < x < max(xs) - 1.0 and min(ys) + 1.0 < y < max(ys) - 1.0
