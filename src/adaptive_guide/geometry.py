"""The one planar-geometry vocabulary of the package (ROS-free, pybullet-free).

Conventions, used everywhere (no other module writes its own copy):

- Angles are wrapped into **[-pi, pi)** by :func:`wrap_angle`, exactly (``fmod`` is exact in
  floating point, so it is idempotent and never moves an angle already in range); the TEB
  alone asks for its atan2(sin, cos) form (``trig=True``, same range, within an ulp).
- A planar pose / transform ``(x, y, yaw)`` maps a point p of the child frame to
  ``R(yaw) p + (x, y)`` in the parent frame; :class:`Pose2D` is that pose, and the vectorised
  :func:`se2_compose`, :func:`se2_inverse`, :func:`se2_apply` work on arrays of shape (..., 3).
  Composition ``a ∘ b`` is "b expressed in a's parent": ``T_ac = T_ab ∘ T_bc``.
- Quaternions are ``(x, y, z, w)`` tuples (the ROS and pybullet order); the yaw of a quaternion
  is the rotation about z of its x axis' projection on the plane.
- :class:`YawFrame` is a frame that differs from its parent by a translation in 3-D and a yaw
  (all frames here keep z up): it maps points, and quaternions by a yaw rotation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import NamedTuple, overload

import numpy as np

Quat = tuple[float, float, float, float]
TWO_PI = 2.0 * math.pi

__all__ = [
    "TWO_PI",
    "Pose2D",
    "Quat",
    "YawFrame",
    "quat_from_yaw",
    "quat_mul",
    "rot2",
    "rpy_matrix",
    "se2_apply",
    "se2_compose",
    "se2_inverse",
    "wrap_angle",
    "yaw_from_quat",
]


@overload
def wrap_angle(a: float, *, trig: bool = False) -> float: ...
@overload
def wrap_angle(a: np.ndarray, *, trig: bool = False) -> np.ndarray: ...
def wrap_angle(a, *, trig=False):
    """``a`` [rad] wrapped into [-pi, pi); a float for a float, an array for an array.

    By default exactly: ``fmod`` is exact and the one correction (± 2 pi) is exact too
    (Sterbenz), so the result is the true representative of ``a`` modulo the double 2 pi:
    idempotent, an angle in range is never moved, floats and arrays agree to the bit.

    ``trig=True`` computes atan2(sin a, cos a) instead (then +pi -> -pi: the same range),
    within an ulp of that representative. Only the TEB uses it: its finite-difference
    Jacobians see the last bit, and its bands (and the closed-loop figures built on them) were
    tuned with this form.
    """
    if trig:
        # numpy's ufuncs for a float too: the TEB's scalars took them (libm may differ by an ulp)
        r = np.arctan2(np.sin(a), np.cos(a))  # in [-pi, pi]; NaN (numpy warns) for inf
        if isinstance(a, np.ndarray):
            r -= TWO_PI * (r >= math.pi)
            return r
        return -math.pi if r >= math.pi else float(r)
    if isinstance(a, np.ndarray):
        # in place on fmod's fresh array: as cheap as atan2(sin, cos)
        r = np.fmod(a, TWO_PI)  # NaN (numpy warns) for inf: bad input stays visible
        r -= TWO_PI * (r >= math.pi)
        r += TWO_PI * (r < -math.pi)
        return r
    if not math.isfinite(a):
        return math.nan  # as the array path gives (math.fmod raises on inf)
    r = math.fmod(a, TWO_PI)
    if r >= math.pi:
        return r - TWO_PI
    if r < -math.pi:
        return r + TWO_PI
    return r


def quat_from_yaw(yaw: float) -> Quat:
    """The (x, y, z, w) quaternion of a rotation by ``yaw`` [rad] about z."""
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


def yaw_from_quat(q: Sequence[float]) -> float:
    """Yaw [rad] in [-pi, pi] of an (x, y, z, w) quaternion (need not be normalised).

    A (near) unit quaternion, |q|² within 1e-6 of 1 (float32-rounded ones from PyBullet
    included), takes the unit formula 1 - 2(y² + z²), to the bit what every wave-1 copy
    computed; another takes w² + x² - y² - z², which keeps the yaw of a scaled quaternion.
    """
    x, y, z, w = q
    if abs(x * x + y * y + z * z + w * w - 1.0) <= 1e-6:
        return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))
    return math.atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z)


def quat_mul(a: Sequence[float], b: Sequence[float]) -> Quat:
    """Hamilton product a ⊗ b of (x, y, z, w) quaternions."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    )


def rot2(x: float, y: float, yaw: float) -> tuple[float, float]:
    """The vector (x, y) rotated by ``yaw`` [rad]."""
    c, s = math.cos(yaw), math.sin(yaw)
    return c * x - s * y, s * x + c * y


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF's fixed-axis roll-pitch-yaw [rad] as a rotation: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


# -- vectorised SE(2) on arrays (..., 3) = (x [m], y [m], yaw [rad]) ---------------------------


def se2_compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a ∘ b`` for poses (..., 3) (broadcasting); the yaw is wrapped into [-pi, pi)."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack(
        [
            a[..., 0] + c * b[..., 0] - s * b[..., 1],
            a[..., 1] + s * b[..., 0] + c * b[..., 1],
            wrap_angle(a[..., 2] + b[..., 2]),
        ],
        axis=-1,
    )


def se2_inverse(a: np.ndarray) -> np.ndarray:
    """``a⁻¹`` for poses (..., 3): ``se2_compose(a, se2_inverse(a))`` is the identity."""
    a = np.asarray(a, dtype=float)
    c, s = np.cos(a[..., 2]), np.sin(a[..., 2])
    return np.stack(
        [
            -(c * a[..., 0] + s * a[..., 1]),
            s * a[..., 0] - c * a[..., 1],
            wrap_angle(-a[..., 2]),
        ],
        axis=-1,
    )


def se2_apply(pose: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points (N, 2) [m] of the child frame of ``pose`` (3,) -> (N, 2) in its parent frame."""
    pose = np.asarray(pose, dtype=float)
    c, s = math.cos(pose[2]), math.sin(pose[2])
    out = np.asarray(points, dtype=float) @ np.array([[c, s], [-s, c]])
    out[..., 0] += pose[0]
    out[..., 1] += pose[1]
    return out


class Pose2D(NamedTuple):
    """A planar pose (x [m], y [m], yaw [rad]): the transform from its frame to its parent
    (odom, map, the base frame for a sensor): a point p in the child frame is R(yaw) p + (x, y).
    A tuple, so ``Pose2D(*arr)`` and ``np.array(pose)`` convert both ways."""

    x: float = 0.0
    y: float = 0.0
    yaw: float = 0.0

    def compose(self, other: Pose2D) -> Pose2D:
        """``self ∘ other``: ``other`` (given in this pose's frame) in this pose's parent."""
        px, py = rot2(other.x, other.y, self.yaw)
        return Pose2D(self.x + px, self.y + py, wrap_angle(self.yaw + other.yaw))

    def inverse(self) -> Pose2D:
        """The parent seen from this pose's frame."""
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return Pose2D(-(c * self.x + s * self.y), s * self.x - c * self.y, wrap_angle(-self.yaw))

    def apply(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 2) in this pose's frame -> (N, 2) in its parent frame [m]."""
        return se2_apply(np.array(self), points)

    def transform_point(self, x: float, y: float) -> tuple[float, float]:
        """One point (x, y) [m] of this pose's frame in its parent frame."""
        px, py = rot2(x, y, self.yaw)
        return self.x + px, self.y + py

    def is_finite(self) -> bool:
        return math.isfinite(self.x) and math.isfinite(self.y) and math.isfinite(self.yaw)


class YawFrame:
    """A frame at (x, y, z) [m] yawed by ``yaw`` [rad] in its parent: maps points and
    quaternions between the two."""

    def __init__(self, x: float, y: float, z: float, yaw: float):
        self.x, self.y, self.z, self.yaw = x, y, z, yaw

    def to_parent(self, p: Sequence[float]) -> tuple[float, float, float]:
        px, py = rot2(p[0], p[1], self.yaw)
        return self.x + px, self.y + py, self.z + p[2]

    def from_parent(self, p: Sequence[float]) -> tuple[float, float, float]:
        px, py = rot2(p[0] - self.x, p[1] - self.y, -self.yaw)
        return px, py, p[2] - self.z

    def quat_to_parent(self, q: Sequence[float]) -> Quat:
        return quat_mul(quat_from_yaw(self.yaw), q)

    def quat_from_parent(self, q: Sequence[float]) -> Quat:
        return quat_mul(quat_from_yaw(-self.yaw), q)

    def compose(self, child: YawFrame) -> YawFrame:
        """This frame's child frame expressed in this frame's parent.

        The yaw is the plain sum, not wrapped: a YawFrame's yaw only enters cos, sin and
        quaternions, which take any angle, and cos/sin of a wrapped sum differ in the last bit,
        which the emulator's walker (discrete step events) amplifies into other trajectories.
        """
        x, y, z = self.to_parent((child.x, child.y, child.z))
        return YawFrame(x, y, z, self.yaw + child.yaw)

    def planar(self) -> Pose2D:
        """The frame's planar part (x, y, yaw)."""
        return Pose2D(self.x, self.y, self.yaw)
