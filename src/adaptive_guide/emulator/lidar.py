"""A 2D LiDAR by ray casting (rayTestBatch) at its mount's height, with the field of view,
resolution, range, noise and dropouts of a safety scanner (LidarParams)."""

from __future__ import annotations

import math
from operator import itemgetter

import numpy as np
import pybullet as p

from adaptive_guide.emulator.config import LidarParams
from adaptive_guide.emulator.robot import RAY_MASK
from adaptive_guide.emulator.scan import ScanData
from adaptive_guide.geometry import YawFrame

_BODY, _FRACTION = itemgetter(0), itemgetter(2)  # fields of a rayTestBatch result


class Lidar2D:
    """Casts one horizontal fan of rays from a frame mounted on the base."""

    def __init__(
        self,
        client: int,
        params: LidarParams,
        frame_id: str,
        mount: YawFrame,
        rng,
        near_pass_m: float = 0.0,
    ):
        """``near_pass_m`` [m] > 0: cast in two passes, to that range then the misses on
        (the same ranges, faster in a world of many triangles); 0: one pass."""
        self.cid = client
        self.near_pass_m = near_pass_m if 0.0 < near_pass_m < params.range_max_m else 0.0
        self.p = params
        self.frame_id = frame_id
        self.mount = mount  # in base_link
        self.rng = rng
        fov = math.radians(params.fov_deg)
        inc = math.radians(params.resolution_deg)
        n = int(round(fov / inc)) + (0 if params.fov_deg >= 360.0 else 1)
        self.angle_min = -0.5 * fov
        self.angle_increment = inc
        self.angles = self.angle_min + inc * np.arange(n)
        self.angle_max = float(self.angles[-1])
        self.period_s = 1.0 / params.rate_hz

    def scan(self, lf: YawFrame, stamp_s: float) -> ScanData:
        """Cast the rays from the laser at ``lf`` (this laser's frame in odom, i.e. ``mount``
        carried by the base)."""
        a = self.angles + lf.yaw
        n = a.size
        R = self.p.range_max_m
        start = np.empty((n, 3))
        start[:, 0], start[:, 1], start[:, 2] = lf.x, lf.y, lf.z
        direction = np.zeros((n, 3))
        direction[:, 0], direction[:, 1] = np.cos(a), np.sin(a)
        near = self.near_pass_m or R
        ids, ranges = self._cast(start, direction, 0.0, near)
        if near < R and (miss := ids < 0).any():
            ids[miss], ranges[miss] = self._cast(start[miss], direction[miss], near, R)
        if self.p.noise_sigma_m > 0:
            ranges += self.rng.normal(0.0, self.p.noise_sigma_m, n)
        ranges[ids < 0] = np.inf
        if self.p.dropout_prob > 0:
            ranges[self.rng.random(n) < self.p.dropout_prob] = np.inf
        ranges[ranges < self.p.range_min_m] = np.inf
        ranges[ranges > R] = np.inf
        return ScanData(
            frame_id=self.frame_id,
            stamp_s=stamp_s,
            angle_min=self.angle_min,
            angle_max=self.angle_max,
            angle_increment=self.angle_increment,
            scan_time=self.period_s,
            range_min=self.p.range_min_m,
            range_max=R,
            ranges=ranges.astype(np.float32),
            hit_ids=ids,
        )

    def _cast(
        self, start: np.ndarray, direction: np.ndarray, r0_m: float, r1_m: float
    ) -> tuple[np.ndarray, np.ndarray]:
        """Hit body ids (-1: none) and ranges [m] from ``start`` of rays along the unit
        ``direction`` (N, 3) between ranges r0_m and r1_m [m]."""
        n = start.shape[0]
        res = p.rayTestBatch(
            start + r0_m * direction,
            start + r1_m * direction,
            collisionFilterMask=RAY_MASK,
            physicsClientId=self.cid,
        )
        # (objectUniqueId, linkIndex, hitFraction, hitPosition, hitNormal) per ray: C-level
        # item getters, 2.7x faster than generator expressions on 541 rays
        ids = np.fromiter(map(_BODY, res), dtype=np.int32, count=n)
        frac = np.fromiter(map(_FRACTION, res), dtype=float, count=n)
        return ids, r0_m + frac * (r1_m - r0_m)
