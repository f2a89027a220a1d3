"""Property tests of adaptive_guide.geometry on random poses (seeded, thousands of samples)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from adaptive_guide.geometry import (
    TWO_PI,
    Pose2D,
    YawFrame,
    quat_from_yaw,
    quat_mul,
    rot2,
    rpy_matrix,
    se2_apply,
    se2_compose,
    se2_inverse,
    wrap_angle,
    yaw_from_quat,
)

RNG = np.random.default_rng(20261215)
N = 5000


def _random_poses(n: int = N) -> np.ndarray:
    xy = RNG.uniform(-50.0, 50.0, size=(n, 2))
    yaw = RNG.uniform(-4.0 * math.pi, 4.0 * math.pi, size=(n, 1))
    return np.hstack([xy, yaw])


def _ang_err(a, b):
    """Angular distance [rad] in [0, pi]."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def _angles() -> np.ndarray:
    return np.concatenate(
        [
            RNG.uniform(-1e4, 1e4, N),
            RNG.uniform(-4.0 * math.pi, 4.0 * math.pi, N),
            np.array([math.pi, -math.pi, 3 * math.pi, -3 * math.pi, 0.0, -0.0, TWO_PI, -TWO_PI]),
            np.nextafter(math.pi, 0.0) * np.ones(1),
            np.nextafter(-math.pi, 0.0) * np.ones(1),
        ]
    )


def test_wrap_of_a_float_is_exact_in_range_and_idempotent():
    for v in _angles():
        w = wrap_angle(float(v))
        assert isinstance(w, float)
        assert -math.pi <= w < math.pi
        assert wrap_angle(w) == w  # exactly idempotent
        assert _ang_err(w, v) < 1e-9  # the same angle
        if -math.pi <= v < math.pi:
            assert w == v  # an angle in range is never moved
    assert wrap_angle(math.pi) == -math.pi and wrap_angle(-math.pi) == -math.pi
    assert wrap_angle(np.nextafter(math.pi, 0.0)) == np.nextafter(math.pi, 0.0)


def test_wrap_of_an_array_is_the_float_path_to_the_bit():
    a = _angles()
    w = wrap_angle(a)
    assert w.shape == a.shape and w.dtype == np.float64
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    np.testing.assert_array_equal(wrap_angle(w), w)  # exactly idempotent
    np.testing.assert_array_equal(w, [wrap_angle(float(v)) for v in a])
    inside = (a >= -math.pi) & (a < math.pi)
    np.testing.assert_array_equal(w[inside], a[inside])
    assert wrap_angle(np.array([math.pi]))[0] == -math.pi


@pytest.mark.parametrize("trig", [False, True])
def test_wrap_of_non_finite_is_nan_for_floats_and_arrays(trig):
    bad = [math.inf, -math.inf, math.nan]
    for v in bad:
        with np.errstate(invalid="ignore"):
            assert math.isnan(wrap_angle(v, trig=trig))
    with np.errstate(invalid="ignore"):  # numpy warns on inf, as it should
        w = wrap_angle(np.array([*bad, 1.0]), trig=trig)
    assert np.all(np.isnan(w[:3])) and w[3] == pytest.approx(1.0, abs=1e-15)


def test_trig_wrap_has_the_same_range_and_is_the_optimisers_form():
    a = _angles()
    w = wrap_angle(a, trig=True)
    assert np.all(w >= -math.pi) and np.all(w < math.pi)
    # fmod reduces by the double 2 pi, sin/cos by the true one: 2.4e-16 rad apart per turn
    turns = np.abs(a) / TWO_PI + 1.0
    assert np.all(_ang_err(w, wrap_angle(a)) <= 1e-15 + 2.5e-16 * turns)
    b = RNG.uniform(-3.0, 3.0, 1000)
    np.testing.assert_array_equal(wrap_angle(b, trig=True), np.arctan2(np.sin(b), np.cos(b)))
    for v in a[:300]:
        f = wrap_angle(float(v), trig=True)
        assert isinstance(f, float) and -math.pi <= f < math.pi
        assert _ang_err(f, v) < 1e-9
    assert wrap_angle(math.pi, trig=True) == -math.pi
    assert wrap_angle(np.array([math.pi]), trig=True)[0] == -math.pi


def test_compose_with_inverse_is_identity():
    a = _random_poses()
    for ident in (se2_compose(a, se2_inverse(a)), se2_compose(se2_inverse(a), a)):
        assert np.max(np.abs(ident[:, :2])) < 1e-9
        assert np.max(_ang_err(ident[:, 2], 0.0)) < 1e-12


def test_compose_is_associative_and_matches_matrices():
    a, b, c = _random_poses(), _random_poses(), _random_poses()
    left = se2_compose(se2_compose(a, b), c)
    right = se2_compose(a, se2_compose(b, c))
    assert np.max(np.abs(left[:, :2] - right[:, :2])) < 1e-9
    assert np.max(_ang_err(left[:, 2], right[:, 2])) < 1e-12

    def mat(p):
        cy, sy = math.cos(p[2]), math.sin(p[2])
        return np.array([[cy, -sy, p[0]], [sy, cy, p[1]], [0.0, 0.0, 1.0]])

    ab = se2_compose(a, b)
    for i in range(200):
        m = mat(a[i]) @ mat(b[i])
        assert np.allclose(m[:2, 2], ab[i, :2], atol=1e-9)
        assert _ang_err(math.atan2(m[1, 0], m[0, 0]), ab[i, 2]) < 1e-12


def test_pose2d_methods_match_the_vectorised_functions():
    a, b = _random_poses(300), _random_poses(300)
    pts = RNG.uniform(-5.0, 5.0, size=(7, 2))
    for pa, pb in zip(a, b, strict=True):
        A, B = Pose2D(*pa), Pose2D(*pb)
        assert np.allclose(A.compose(B), se2_compose(pa, pb), atol=1e-12)
        assert np.allclose(A.inverse(), se2_inverse(pa), atol=1e-12)
        assert np.allclose(A.apply(pts), se2_apply(pa, pts), atol=1e-12)
        assert np.allclose(A.transform_point(*pts[0]), se2_apply(pa, pts[:1])[0], atol=1e-12)
        # apply then inverse-apply is the identity on points
        back = A.inverse().apply(A.apply(pts))
        assert np.max(np.abs(back - pts)) < 1e-9
        assert -math.pi <= A.compose(B).yaw < math.pi


def test_apply_is_a_rigid_motion():
    pose = _random_poses(1)[0]
    pts = RNG.uniform(-5.0, 5.0, size=(50, 2))
    out = se2_apply(pose, pts)
    d_in = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
    d_out = np.linalg.norm(out[:, None] - out[None], axis=-1)
    assert np.max(np.abs(d_in - d_out)) < 1e-9
    assert np.allclose(se2_apply(pose, np.zeros((1, 2)))[0], pose[:2])


@pytest.mark.parametrize("yaw", [*RNG.uniform(-3 * math.pi, 3 * math.pi, 200), math.pi, -math.pi])
def test_yaw_quaternion_round_trip(yaw):
    q = quat_from_yaw(yaw)
    assert abs(math.fsum(v * v for v in q) - 1.0) < 1e-12
    assert _ang_err(yaw_from_quat(q), yaw) < 1e-12
    # a quaternion scaled by any positive factor has the same yaw
    assert _ang_err(yaw_from_quat(tuple(3.0 * v for v in q)), yaw) < 1e-12
    # a unit one gets the unit formula bit for bit (what every wave-1 copy computed)
    x, y, z, w = q
    assert yaw_from_quat(q) == math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    # float32 rounding (PyBullet's link states) keeps the unit formula
    q32 = tuple(float(np.float32(v)) for v in q)
    x, y, z, w = q32
    assert yaw_from_quat(q32) == math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def test_quat_mul_adds_yaws_and_has_identity():
    for a, b in RNG.uniform(-math.pi, math.pi, size=(200, 2)):
        q = quat_mul(quat_from_yaw(a), quat_from_yaw(b))
        assert _ang_err(yaw_from_quat(q), a + b) < 1e-12
    q = (0.1, -0.3, 0.5, 0.8)
    assert np.allclose(quat_mul((0.0, 0.0, 0.0, 1.0), q), q)
    assert np.allclose(quat_mul(q, (0.0, 0.0, 0.0, 1.0)), q)


def test_yaw_frame_round_trips_and_composes():
    for p in _random_poses(200):
        f = YawFrame(p[0], p[1], 0.3, p[2])
        pt = tuple(RNG.uniform(-3.0, 3.0, 3))
        assert np.allclose(f.from_parent(f.to_parent(pt)), pt, atol=1e-9)
        q = quat_from_yaw(0.4)
        assert np.allclose(f.quat_from_parent(f.quat_to_parent(q)), q, atol=1e-12)
        child = YawFrame(0.5, -0.2, 0.1, 1.0)
        both = f.compose(child)
        assert np.allclose(both.to_parent(pt), f.to_parent(child.to_parent(pt)), atol=1e-9)
        planar = f.compose(child).planar()
        ref = Pose2D(*p).compose(child.planar())
        assert np.allclose(planar[:2], ref[:2], atol=1e-9)
        assert _ang_err(planar.yaw, ref.yaw) < 1e-12
        assert both.yaw == f.yaw + child.yaw  # the plain sum (cos/sin take any angle)


def test_rpy_matrix_is_urdfs_fixed_axis_rotation():
    def rx(a):
        c, s_ = math.cos(a), math.sin(a)
        return np.array([[1, 0, 0], [0, c, -s_], [0, s_, c]])

    def ry(a):
        c, s_ = math.cos(a), math.sin(a)
        return np.array([[c, 0, s_], [0, 1, 0], [-s_, 0, c]])

    def rz(a):
        c, s_ = math.cos(a), math.sin(a)
        return np.array([[c, -s_, 0], [s_, c, 0], [0, 0, 1]])

    for r, p, y in RNG.uniform(-math.pi, math.pi, size=(100, 3)):
        m = rpy_matrix(r, p, y)
        assert np.allclose(m, rz(y) @ ry(p) @ rx(r), atol=1e-12)
        assert np.allclose(m @ m.T, np.eye(3), atol=1e-12) and np.linalg.det(m) > 0
    # a pure yaw is the planar rotation and its quaternion's yaw
    yaw = 0.7
    assert np.allclose(rpy_matrix(0.0, 0.0, yaw)[:2, 0], rot2(1.0, 0.0, yaw), atol=1e-15)
