"""Synthetic 2D laser scans of legs (circles) and walls (segments), for tests and examples.

A ray caster: each beam returns the nearest intersection with the scene, or +inf beyond the
maximum range (as real drivers report "no return").
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from adaptive_guide.geometry import Pose2D

LEG_RADIUS_M = 0.06


@dataclass
class Scene:
    """Circles (x, y, radius) and segments (x0, y0, x1, y1) in the world/base frame [m]."""

    circles: list[tuple[float, float, float]] = field(default_factory=list)
    segments: list[tuple[float, float, float, float]] = field(default_factory=list)

    def add_person(
        self,
        centre_xy: tuple[float, float],
        heading_rad: float = 0.0,
        phase_rad: float | None = None,
        stride_m: float = 0.3,
        stance_width_m: float = 0.2,
        leg_radius_m: float = LEG_RADIUS_M,
    ) -> list[np.ndarray]:
        """Two legs around centre_xy; phase_rad (gait phase) swings them along the heading
        (None = standing). Returns the legs' centres."""
        c = np.asarray(centre_xy, dtype=float)
        fwd = np.array([math.cos(heading_rad), math.sin(heading_rad)])
        left = np.array([-fwd[1], fwd[0]])
        swing = 0.0 if phase_rad is None else 0.5 * stride_m * math.sin(phase_rad)
        legs = [
            c + left * stance_width_m / 2 + fwd * swing,
            c - left * stance_width_m / 2 - fwd * swing,
        ]
        for leg in legs:
            self.circles.append((float(leg[0]), float(leg[1]), leg_radius_m))
        return legs


@dataclass(frozen=True)
class LaserModel:
    angle_min_rad: float = -2.356
    angle_max_rad: float = 2.356
    angle_increment_rad: float = math.radians(0.5)
    range_min_m: float = 0.05
    range_max_m: float = 10.0

    @property
    def n_beams(self) -> int:
        return int(round((self.angle_max_rad - self.angle_min_rad) / self.angle_increment_rad)) + 1


def cast(
    scene: Scene,
    sensor: Pose2D,
    laser: LaserModel | None = None,
    noise_std_m: float = 0.0,
    rng: np.random.Generator | None = None,
) -> np.ndarray:
    """Ranges [m] of the laser at ``sensor`` (pose in the scene's frame) looking at ``scene``."""
    laser = laser or LaserModel()
    a = sensor.yaw + laser.angle_min_rad + laser.angle_increment_rad * np.arange(laser.n_beams)
    d = np.column_stack((np.cos(a), np.sin(a)))
    o = np.array([sensor.x, sensor.y])
    r = np.full(len(a), np.inf)
    for cx, cy, rad in scene.circles:
        oc = o - (cx, cy)
        b = d @ oc
        disc = b * b - (oc @ oc - rad * rad)
        with np.errstate(invalid="ignore"):
            t = -b - np.sqrt(disc)
        hit = (disc >= 0) & (t > 0)
        r = np.where(hit, np.minimum(r, t), r)
    for x0, y0, x1, y1 in scene.segments:
        e = np.array([x1 - x0, y1 - y0])
        w = np.array([x0, y0]) - o
        den = d[:, 0] * e[1] - d[:, 1] * e[0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (w[0] * e[1] - w[1] * e[0]) / den
            u = (w[0] * d[:, 1] - w[1] * d[:, 0]) / den
        hit = (np.abs(den) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        r = np.where(hit, np.minimum(r, t), r)
    if noise_std_m > 0:
        rng = rng or np.random.default_rng(0)
        r = r + rng.normal(0.0, noise_std_m, len(r))
    r[r > laser.range_max_m] = np.inf
    return r
