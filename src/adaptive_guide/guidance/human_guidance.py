"""Human guidance planner (paper Sec. II-G, Algorithm 1), ROS-free.

Inputs: X_B_targets (a list of planar poses in odom; from the obstacle avoidance or from a
predefined trajectory, the core does not care), X_B (the base pose in odom) and y_A_adaptive.
Outputs, all in odom: X_B_target, X_EE_des, X̂_EE_des (the equilibrium of the Cartesian
impedance controller) and X_H_des.

Frames and signs (documented in docs/guidance.md):
- every history is kept in odom; the yaw of X_EE_des and X_H_des is the direction of motion
  along their history, so their x axes point along the motion (Sec. II-F, II-G);
- lines 14-15 shift X_EE_des by y_A_adaptive along the y axis of its own motion frame (left of
  the motion). The paper says "w.r.t. the arm base frame"; on MOCA that axis is parallel to the
  base's y. Our arm_link0 is yawed by pi, so its y is the base's -y, and shifting along it would
  push the person further out. The motion-frame y is the axis that moves X̂_EE_des opposite to
  the person's lateral deviation (Sec. III-B, points A and B of Fig. 4).
- X̂_EE_des's orientation is the handle's orientation in the default posture (expressed in
  base_link) yawed by the motion direction, so the controller's rotational spring keeps the
  handle as it is while its x-y frame follows the path.
"""

from __future__ import annotations

import csv
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from adaptive_guide import robot_description as rd
from adaptive_guide.geometry import Pose2D, quat_from_yaw, quat_mul
from adaptive_guide.guidance.history import PoseHistory
from adaptive_guide.params import param


@dataclass(frozen=True)
class HumanGuidanceParams:
    """config/human_guidance.yaml."""

    # D1: X_B_target is the first target at least this far from X_B (Alg. 1 lines 1-6)
    lookahead_d1_m: float = param(1.0, lo=0.0, hi=10.0, lo_open=True)
    # D2: horizontal distance base_link -> ee_link in DEFAULT_ARM_POSTURE (0.804 m) (7-13)
    ee_distance_d2_m: float = param(rd.HANDLE_DISTANCE_M, lo=0.0, hi=3.0, lo_open=True)
    # D3: desired distance hand -> person's legs centre (16-22)
    human_distance_d3_m: float = param(rd.PERSON_DISTANCE_M, lo=0.0, hi=3.0, lo_open=True)
    # z of X_EE_des: ee_link height in the default posture (line 10)
    hand_height_m: float = param(rd.HANDLE_HEIGHT_M, lo=0.0, hi=2.0)
    # z of X_H_des: height of the 2D lasers (line 19)
    laser_height_m: float = param(rd.LASER_HEIGHT_M, lo=0.0, hi=2.0)
    # arc length kept in each history; must exceed D2 and D3
    history_length_m: float = param(3.0, lo=0.0, hi=100.0, lo_open=True)
    # a new history sample once the pose moved this far
    history_spacing_m: float = param(0.02, lo=0.0, hi=0.5, lo_open=True)
    # bound of the lateral shift |y_A_adaptive| applied to X̂_EE_des (arm reach)
    max_y_shift_m: float = param(0.40, lo=0.0, hi=1.0)
    # ee_link orientation in base_link in DEFAULT_ARM_POSTURE (x, y, z, w)
    handle_quaternion_in_base_xyzw: list[float] = param([0.3825, 0.9240, 0.0, 0.0], lo=-1, hi=1)
    # node: update rate, input timeouts, fixed frame of inputs and outputs
    rate_hz: float = param(50.0, lo=1.0, hi=1000.0)
    odom_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    y_adaptive_timeout_s: float = param(0.5, lo=0.0, lo_open=True)
    odom_frame: str = param("odom")
    # predefined trajectory (validation experiment): a CSV/YAML file of targets in odom;
    # empty = take X_B_targets from /obstacle_avoidance/targets
    targets_file: str = param("")
    # the predefined trajectory is resampled to targets at most this far apart
    targets_spacing_m: float = param(0.10, lo=0.0, hi=1.0, lo_open=True)
    # with a targets_file: hold (no targets, zero virtual torque) until the first goal on
    # /move_base_simple/goal, the operator's "go", so the walk starts at a known instant and
    # from rest; False = follow the trajectory from the node's start
    start_on_goal: bool = param(True)

    def __post_init__(self) -> None:
        if self.history_length_m <= max(self.ee_distance_d2_m, self.human_distance_d3_m):
            raise ValueError(
                "history_length_m must exceed ee_distance_d2_m and human_distance_d3_m"
            )
        if self.history_spacing_m >= self.history_length_m:
            raise ValueError("history_spacing_m must be below history_length_m")
        if len(self.handle_quaternion_in_base_xyzw) != 4:
            raise ValueError("handle_quaternion_in_base_xyzw needs 4 values (x, y, z, w)")
        n = math.sqrt(sum(c * c for c in self.handle_quaternion_in_base_xyzw))
        if abs(n - 1.0) > 1e-2:
            raise ValueError("handle_quaternion_in_base_xyzw is not a unit quaternion")


@dataclass(frozen=True)
class GuidanceOutput:
    """Algorithm 1's outputs in odom; z [m] of the 3D poses, quaternions (x, y, z, w)."""

    base_target: Pose2D  # X_B_target (the base itself when there is no target: hold)
    ee_des: Pose2D  # X_EE_des before the shift (x along the motion)
    ee_des_hat: Pose2D  # X̂_EE_des, the impedance equilibrium
    ee_z_m: float
    ee_quaternion_xyzw: tuple[float, float, float, float]
    human_des: Pose2D  # X_H_des (Σ_H_des: x along the motion, z up)
    human_z_m: float
    y_shift_m: float  # the shift actually applied


class TargetSelector:
    """Alg. 1 lines 1-6 with a progress index so a full predefined trajectory works too.

    The search starts after the segment of the target polyline closest to X_B (for a local plan
    that starts at the robot this is target 1, and target 0 sits at the robot, less than D1
    away: the paper's loop). A freshly set list looks for that segment along the whole list;
    while the same list is kept (predefined trajectory) the segment index only moves forward,
    over the segments within ``window_m`` of arc length ahead, so targets already passed, which
    may again be D1 away, are never picked.
    """

    def __init__(self, d1_m: float, window_m: float):
        self.d1_m = d1_m
        self.window_m = window_m
        self._targets: list[Pose2D] = []
        self._progress = 0  # index of the segment (targets[i], targets[i + 1]) the base is on
        self._fresh = True

    @property
    def targets(self) -> list[Pose2D]:
        return self._targets

    def set_targets(self, targets: Sequence[Pose2D]) -> None:
        """Replace X_B_targets (non-finite poses are dropped)."""
        self._targets = [
            Pose2D(*t) for t in targets if all(math.isfinite(v) for v in (t.x, t.y, t.yaw))
        ]
        self._progress = 0
        self._fresh = True

    def _segment_distance(self, i: int, base: Pose2D) -> float:
        a, b = self._targets[i], self._targets[i + 1]
        vx, vy = b.x - a.x, b.y - a.y
        vv = vx * vx + vy * vy
        u = 0.0 if vv <= 0.0 else min(max(((base.x - a.x) * vx + (base.y - a.y) * vy) / vv, 0), 1)
        return math.hypot(a.x + u * vx - base.x, a.y + u * vy - base.y)

    def select(self, base: Pose2D) -> Pose2D | None:
        """X_B_target for the base pose ``base``; the last target when none is D1 away
        (approaching the goal), None when there are no targets."""
        t = self._targets
        if not t:
            return None
        n_seg = len(t) - 1
        if n_seg >= 1:
            if self._fresh:
                candidates = range(n_seg)
                self._fresh = False
            else:
                candidates, arc = [self._progress], 0.0
                for i in range(self._progress + 1, n_seg):
                    arc += math.hypot(t[i].x - t[i - 1].x, t[i].y - t[i - 1].y)
                    if arc > self.window_m and len(candidates) >= 2:
                        break
                    candidates.append(i)
            self._progress = min(candidates, key=lambda i: self._segment_distance(i, base))
        for target in t[self._progress + 1 if n_seg >= 1 else 0 :]:  # lines 1-6
            if math.hypot(target.x - base.x, target.y - base.y) >= self.d1_m:
                return target
        return t[-1]


class HumanGuidance:
    """Algorithm 1, one call per control cycle; keeps the two histories between calls."""

    def __init__(self, params: HumanGuidanceParams):
        self.p = params
        self.selector = TargetSelector(params.lookahead_d1_m, 2.0 * params.lookahead_d1_m)
        self.base_history = PoseHistory(params.history_length_m, params.history_spacing_m)
        self.ee_history = PoseHistory(params.history_length_m, params.history_spacing_m)

    def set_targets(self, targets: Sequence[Pose2D]) -> None:
        self.selector.set_targets(targets)

    def reset(self) -> None:
        self.base_history.clear()
        self.ee_history.clear()

    def update(self, base: Pose2D, y_adaptive_m: float) -> GuidanceOutput | None:
        """Run Algorithm 1 for the base pose ``base`` (odom) and y_A_adaptive [m].

        Returns None only for a non-finite base pose. A non-finite y_A_adaptive counts as 0.
        """
        p = self.p
        if not all(math.isfinite(v) for v in base):
            return None
        if not math.isfinite(y_adaptive_m):
            y_adaptive_m = 0.0
        # lines 1-6 (no targets: the base's own pose, i.e. zero virtual torque)
        target = self.selector.select(base) or base
        # lines 7-13: the base pose at D2 from X_B in X_B[0..t-1]
        self.base_history.append(base)
        ee = self.base_history.at_distance(p.ee_distance_d2_m, base.x, base.y)
        assert ee is not None  # the history holds at least `base`
        # lines 14-15: shift along the y axis of the motion frame of X_EE_des (module doc)
        y = min(max(y_adaptive_m, -p.max_y_shift_m), p.max_y_shift_m)
        ee_hat = Pose2D(*ee.transform_point(0.0, y), ee.yaw)
        q = quat_mul(quat_from_yaw(ee.yaw), p.handle_quaternion_in_base_xyzw)
        # lines 16-22: the pose at D3 from X_EE_des in X_EE_des[0..t-1] (unshifted)
        self.ee_history.append(ee)
        h = self.ee_history.at_distance(p.human_distance_d3_m, ee.x, ee.y)
        assert h is not None
        return GuidanceOutput(
            base_target=target,
            ee_des=ee,
            ee_des_hat=ee_hat,
            ee_z_m=p.hand_height_m,
            ee_quaternion_xyzw=q,
            human_des=h,
            human_z_m=p.laser_height_m,
            y_shift_m=y,
        )


def load_targets_file(path: str | Path, spacing_m: float = 0.0) -> list[Pose2D]:
    """A predefined trajectory: X_B_targets in odom from a file.

    CSV: one target a line, ``x_m, y_m[, yaw_rad]``, '#' starts a comment. YAML: a list of
    ``[x, y]``/``[x, y, yaw]`` or under the key ``targets``. A missing yaw is the direction to
    the next target (the last one keeps the previous). ``spacing_m`` > 0 resamples the
    polyline to targets at most that far apart (a sparse corner list would otherwise make the
    first target D1 away the next corner, and the base would cut the corner). Raises
    ValueError on a bad file.
    """
    path = Path(path)
    text = path.read_text()
    rows: list[list[float]] = []
    if path.suffix in (".yaml", ".yml"):
        data = yaml.safe_load(text) or []
        if isinstance(data, dict):
            data = data.get("targets", [])
        rows = [[float(v) for v in r] for r in data]
    else:
        for line in csv.reader(ln.split("#", 1)[0] for ln in text.splitlines()):
            if line and any(c.strip() for c in line):
                rows.append([float(c) for c in line if c.strip()])
    if not rows or any(len(r) not in (2, 3) for r in rows):
        raise ValueError(f"{path}: need one or more targets of 2 or 3 numbers (x, y[, yaw])")
    out: list[Pose2D] = []
    for i, r in enumerate(rows):
        if len(r) == 3:
            yaw = r[2]
        elif i + 1 < len(rows):
            yaw = math.atan2(rows[i + 1][1] - r[1], rows[i + 1][0] - r[0])
        else:
            yaw = out[-1].yaw if out else 0.0
        out.append(Pose2D(r[0], r[1], yaw))
    if not all(math.isfinite(v) for t in out for v in t):
        raise ValueError(f"{path}: non-finite target")
    return densify(out, spacing_m) if spacing_m > 0.0 else out


def densify(targets: Sequence[Pose2D], spacing_m: float) -> list[Pose2D]:
    """The polyline through ``targets`` with extra targets so that none are more than
    ``spacing_m`` apart; inserted targets take their segment's direction as yaw."""
    out: list[Pose2D] = []
    for a, b in itertools.pairwise(targets):
        d = math.hypot(b.x - a.x, b.y - a.y)
        n = max(1, math.ceil(d / spacing_m - 1e-9))
        yaw = math.atan2(b.y - a.y, b.x - a.x) if d > 0 else a.yaw
        out.append(a)
        out.extend(
            Pose2D(a.x + (b.x - a.x) * i / n, a.y + (b.y - a.y) * i / n, yaw) for i in range(1, n)
        )
    out.append(targets[-1])
    return out
