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


@dataclass
class WalkFrame:
    """One instant of :func:`guided_walk`: the base in odom and the guided person's body."""

    t_s: float
    base: Pose2D  # base_link in odom
    person_xy: np.ndarray  # pelvis / legs' centre in odom [m]
    heading_rad: float  # the person's walking direction in odom
    phase_rad: float  # gait phase (advances with the distance walked)
    handle_base: np.ndarray  # the handle (ee_link) in base_link [m], as tf gives it


def box(cx: float, cy: float, side_m: float) -> list[tuple[float, float, float, float]]:
    """The four sides (segments) of a square box centred at (cx, cy) [m]."""
    h = side_m / 2
    c = [(cx - h, cy - h), (cx + h, cy - h), (cx + h, cy + h), (cx - h, cy + h)]
    return [(*c[i], *c[(i + 1) % 4]) for i in range(4)]


def table(
    cx: float, cy: float, length_m: float, width_m: float, leg_radius_m: float = 0.025
) -> list[tuple[float, float, float]]:
    """The four legs (circles) of a table centred at (cx, cy), long side along x [m]."""
    return [
        (cx + sx * length_m / 2, cy + sy * width_m / 2, leg_radius_m)
        for sx in (-1, 1)
        for sy in (-1, 1)
    ]


def guided_walk(
    base_cmd,
    duration_s: float,
    dt_s: float,
    handle_xy: tuple[float, float] = (-0.80, 0.0),
    rest_offset_m: float = 0.50,
    max_from_handle_m: float = 0.70,
    speed_mps: float = 1.4,
    response_s: float = 0.4,
    stride_m: float = 0.8,
    arm_compliance: float = 0.5,
    max_handle_shift_m: float = 0.65,
) -> list[WalkFrame]:
    """A base driven by base_cmd(t) -> (v [m/s], w [rad/s]) (unicycle, from the odom origin)
    with a person holding its handle (handle_xy in base_link): the person walks towards the
    point rest_offset_m behind the handle (response time response_s, at most speed_mps), and
    the arm keeps the pelvis within max_from_handle_m of the handle, so in a sharp turn the
    person swings round beside the handle as the emulator's walker does. The compliant arm
    lets the handle follow the person's pull: it shifts from its nominal place by
    arm_compliance x the person's offset from their rest place (at most max_handle_shift_m),
    the lag of the arm in the emulator's sharp turns. The gait phase advances by 2 pi per
    stride_m walked."""
    x = y = yaw = 0.0
    hx, hy = handle_xy
    p = np.array([hx - rest_offset_m, hy])
    heading, phase = 0.0, 0.0
    out = []
    shift = np.zeros(2)  # the handle's shift from its nominal place, base_link [m]
    for k in range(int(round(duration_s / dt_s)) + 1):
        t = k * dt_s
        base = Pose2D(x, y, yaw)
        h_base = np.array([hx, hy]) + shift
        handle = np.array(base.transform_point(*h_base))
        back = np.array(base.transform_point(h_base[0] - rest_offset_m, h_base[1]))
        v = (back - p) / response_s
        speed = float(np.hypot(*v))
        if speed > speed_mps:
            v *= speed_mps / speed
        new = p + v * dt_s
        d = new - handle
        if np.hypot(*d) > max_from_handle_m:  # held by the arm
            new = handle + d / np.hypot(*d) * max_from_handle_m
        step = new - p
        if np.hypot(*step) > 1e-4:
            heading = math.atan2(step[1], step[0])
        phase += 2 * math.pi * float(np.hypot(*step)) / stride_m
        p = new
        out.append(WalkFrame(t, base, p.copy(), heading, phase, h_base))
        pb = np.array(base.inverse().transform_point(*p))
        shift = arm_compliance * (pb - (hx - rest_offset_m, hy))
        if np.hypot(*shift) > max_handle_shift_m:
            shift *= max_handle_shift_m / np.hypot(*shift)
        vb, wb = base_cmd(t)
        x += vb * math.cos(yaw) * dt_s
        y += vb * math.sin(yaw) * dt_s
        yaw += wb * dt_s
    return out


#: our robot's lasers in base_link (urdf/adaptive_guide.urdf): rear-right and front-left
#: corners, yawed 45 deg outwards
REAR_LASER = Pose2D(-0.45, -0.27, -3 * math.pi / 4)
FRONT_LASER = Pose2D(0.45, 0.27, math.pi / 4)


@dataclass
class WalkResult:
    """Per scan: the tracker's output and the truth in base_link, and the scan's frame."""

    outputs: list
    truth_base: list[np.ndarray]  # the guided person's centre in base_link [m]
    others_base: list[list[np.ndarray]]  # other people's centres in base_link [m]
    frames: list[WalkFrame]


def track_walk(
    tracker,
    frames: list[WalkFrame],
    scene_extra=None,
    others=None,
    every: int = 1,
    lasers: tuple[Pose2D, ...] = (REAR_LASER, FRONT_LASER),
    use_odom: bool = True,
    noise_std_m: float = 0.005,
    seed: int = 0,
    hidden=None,
    odom_missing=None,
) -> WalkResult:
    """Scan the walk with the lasers in turn (one scan per ``every`` frames) and track it.

    scene_extra: a Scene of fixed things in odom (furniture, walls); others(t) -> list of
    (centre (2,), heading [rad], phase [rad] or None) of other people in odom. use_odom: give
    the tracker the base's pose in odom and the handle's place, as the node reads them from
    tf (False: the tracker sees the base frame only, as before issue 12). hidden(t) -> bool:
    the guided person is not in the scene then (occluded). odom_missing(t) -> bool: no odometry
    for that scan (an odom freeze: tf has none)."""
    rng = np.random.default_rng(seed)
    res = WalkResult([], [], [], [])
    for k, fr in enumerate(frames[::every]):
        scene = Scene(
            list(scene_extra.circles) if scene_extra else [],
            list(scene_extra.segments) if scene_extra else [],
        )
        if hidden is None or not hidden(fr.t_s):
            scene.add_person(fr.person_xy, fr.heading_rad, fr.phase_rad, stride_m=0.4)
        people = others(fr.t_s) if others else []
        for c, h, ph in people:
            scene.add_person(c, h, ph, stride_m=0.4)
        laser = lasers[k % len(lasers)]
        sensor = fr.base.compose(laser)
        laser_model = LaserModel()
        r = cast(scene, sensor, laser_model, noise_std_m, rng)
        out = tracker.process_scan(
            fr.t_s,
            r,
            laser_model.angle_min_rad,
            laser_model.angle_increment_rad,
            laser_model.range_min_m,
            laser_model.range_max_m,
            laser,
            source=f"laser{k % len(lasers)}",
            base_in_odom=fr.base
            if use_odom and not (odom_missing and odom_missing(fr.t_s))
            else None,
            handle_xy=fr.handle_base if use_odom else None,
        )
        inv = fr.base.inverse()
        res.outputs.append(out)
        res.truth_base.append(np.array(inv.transform_point(*fr.person_xy)))
        res.others_base.append([np.array(inv.transform_point(*c)) for c, _, _ in people])
        res.frames.append(fr)
    return res
