"""Small geometry shared by the cores (ROS-free): quaternions as (x, y, z, w) tuples."""

from __future__ import annotations

from collections.abc import Sequence

Quat = tuple[float, float, float, float]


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
