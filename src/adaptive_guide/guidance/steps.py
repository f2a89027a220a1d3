"""What each guidance node does every cycle, ROS-free: one class per node, used by the node
(which only converts messages and publishes) and by the in-process lane
(:mod:`adaptive_guide.experiments.lane`), so both run the same per-cycle logic.

Each step owns its node's inputs (:class:`Input`: the latest value and when it arrived, judged
stale after the node's ``*_timeout_s``), the buffers (the /odom history for the lookup at a
/human_pose stamp), the frame checks and the conversions to its core's types, and calls the
core. Times are explicit (``now_s``: ROS time in a node, sim time in sim; the lane's emulator
time), so a step is unit-tested without a clock. ``on_*`` methods take one input and return
None when it was accepted, else the reason it was ignored (the node logs it); ``step(now_s)``
runs one cycle on the fresh inputs and never raises on missing or stale ones: it gives the
core's safe output (no publication, α_B = 0, zero torque, the stale stop).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Generic, TypeVar

import numpy as np

from adaptive_guide.geometry import Pose2D
from adaptive_guide.guidance.adaptive_pulling import (
    AdaptivePulling,
    AdaptivePullingParams,
    PullingOutput,
)
from adaptive_guide.guidance.base_admittance import (
    BaseAdmittance,
    BaseAdmittanceParams,
    urdf_fixed_transform,
    wrench_to_base,
)
from adaptive_guide.guidance.history import StampedPoseBuffer
from adaptive_guide.guidance.human_guidance import (
    GuidanceOutput,
    HumanGuidance,
    HumanGuidanceParams,
)
from adaptive_guide.guidance.virtual_torques import (
    VirtualTorquesParams,
    target_in_base,
    virtual_torques,
)

T = TypeVar("T")
Triple = tuple[float, float, float]
#: frame -> (R_base_frame 3x3, the point where a wrench in that frame's axes acts, base_link [m])
FrameLookup = Callable[[str], "tuple[np.ndarray, np.ndarray] | None"]

__all__ = [
    "AdaptivePullingStep",
    "ArmMount",
    "BaseAdmittanceStep",
    "HumanGuidanceStep",
    "Input",
    "VirtualTorquesStep",
    "to_odom",
]


def _finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


class Input(Generic[T]):
    """The latest value of an input and the time [s] it arrived.

    Staleness is judged on arrival time, not on header stamps, so a publisher that leaves
    stamps at zero still works and a dead publisher is always noticed. A value that arrived
    more than ``timeout_s`` in the future (time ran back: a sim restart) is stale too.
    """

    def __init__(self, timeout_s: float):
        self.timeout_s = timeout_s
        self.value: T | None = None
        self.frame_id = ""
        self.received_s = -math.inf

    def set(self, value: T | None, now_s: float, frame_id: str = "") -> None:
        self.value = value
        self.frame_id = frame_id
        self.received_s = now_s

    def fresh(self, now_s: float) -> T | None:
        """The value if it arrived within the timeout of ``now_s`` [s], else None."""
        age = now_s - self.received_s
        if self.value is None or age > self.timeout_s or age < -self.timeout_s:
            return None
        return self.value


def to_odom(base: Pose2D, h: Sequence[float]) -> tuple[float, float]:
    """A position (x, y) [m] from base_link into odom with the base pose ``base`` (odom).

    The map of ``base.transform_point(*h)``, written out because that one sums in another
    order: the last-bit difference, amplified by the closed loop (legs tracker, walker), moved
    a short validation trial's mean |p_y| by 1e-4 m, and the study's figures stay bit-identical
    across the refactor that introduced these steps (a unit test pins the two to 1e-12 m).
    """
    c, s = math.cos(base.yaw), math.sin(base.yaw)
    return (base.x + c * h[0] - s * h[1], base.y + s * h[0] + c * h[1])


class HumanGuidanceStep:
    """nodes/human_guidance's cycle: Algorithm 1 on the fresh X_B and the last y_A_adaptive."""

    def __init__(self, params: HumanGuidanceParams):
        self.p = params
        self.core = HumanGuidance(params)
        self.odom: Input[Pose2D] = Input(params.odom_timeout_s)
        self.y_adaptive: Input[float] = Input(params.y_adaptive_timeout_s)

    def on_odom(self, now_s: float, pose: Pose2D | None, frame_id: str = "") -> str | None:
        """X_B (odom). Non-finite or in another frame: ignored (the old one ages out)."""
        if pose is None or not _finite(pose):
            return "non-finite /odom ignored"
        if frame_id and frame_id != self.p.odom_frame:
            return f"/odom in {frame_id!r}, expected {self.p.odom_frame!r}: ignored"
        self.odom.set(pose, now_s)
        return None

    def on_y_adaptive(self, now_s: float, y_m: float) -> None:
        self.y_adaptive.set(y_m, now_s)

    def set_targets(self, targets: Sequence[Pose2D], frame_id: str = "") -> str | None:
        """X_B_targets (odom); in another frame: ignored."""
        if frame_id and frame_id != self.p.odom_frame:
            return f"targets in {frame_id!r}, expected {self.p.odom_frame!r}: ignored"
        self.core.set_targets(targets)
        return None

    def step(self, now_s: float) -> GuidanceOutput | None:
        """Alg. 1 for the fresh X_B; None (publish nothing) without a fresh /odom. A stale
        y_A_adaptive counts as 0 (no shift)."""
        base = self.odom.fresh(now_s)
        if base is None:
            return None
        y = self.y_adaptive.fresh(now_s)
        return self.core.update(base, 0.0 if y is None else y)


class AdaptivePullingStep:
    """nodes/adaptive_pulling's cycle: Σ_H into odom (with the base pose at its stamp) and
    eqs. 13-17 against Σ_H_des; the safe output (α_B = 0) when either is stale or invalid."""

    def __init__(self, params: AdaptivePullingParams):
        self.p = params
        self.core = AdaptivePulling(params)
        self.odom_buf = StampedPoseBuffer(max_age_s=params.odom_buffer_s)
        self.odom: Input[Pose2D] = Input(params.odom_timeout_s)
        self.human: Input[tuple[float, float]] = Input(params.human_timeout_s)  # Σ_H, odom
        self.desired: Input[Pose2D] = Input(params.desired_timeout_s)  # Σ_H_des, odom
        self.missing: str | None = None  # what the last step lacked ("Σ_H", "Σ_H_des")

    def on_odom(self, now_s: float, stamp_s: float, pose: Pose2D | None) -> None:
        """X_B (odom) stamped ``stamp_s`` [s]; non-finite: ignored."""
        if pose is None or not _finite(pose):
            return
        self.odom_buf.add(stamp_s, pose)
        self.odom.set(pose, now_s)

    def on_human(
        self, now_s: float, stamp_s: float, xy: Sequence[float] | None, frame_id: str
    ) -> str | None:
        """Σ_H position [m] in odom, or in base_link (or no frame) moved into odom with the
        base pose at ``stamp_s`` (the newest fresh one when the stamp is 0). Non-finite: the
        person is lost; no base pose at the stamp: ignored."""
        if xy is None or not _finite(xy):
            self.human.set(None, now_s)
            return "non-finite /human_pose: person lost"
        if frame_id == self.p.odom_frame:
            self.human.set((xy[0], xy[1]), now_s)
            return None
        if frame_id not in (self.p.base_frame, ""):
            return f"/human_pose in {frame_id!r}: ignored"
        if stamp_s > 0:
            base = self.odom_buf.at(stamp_s, tolerance_s=self.p.odom_stamp_tolerance_s)
        else:
            base = self.odom.fresh(now_s)
        if base is None or self.odom.fresh(now_s) is None:
            return "no base pose at the /human_pose stamp"
        self.human.set(to_odom(base, xy), now_s)
        return None

    def on_desired(self, now_s: float, pose: Pose2D | None, frame_id: str = "") -> str | None:
        """Σ_H_des (odom); in another frame: ignored."""
        if frame_id not in (self.p.odom_frame, ""):
            return f"desired pose in {frame_id!r}: ignored"
        self.desired.set(pose, now_s)
        return None

    def step(self, now_s: float) -> PullingOutput:
        """Eqs. 13-17 on the fresh Σ_H and Σ_H_des; ``lost()`` (α_B = 0) without them."""
        h, d = self.human.fresh(now_s), self.desired.fresh(now_s)
        if h is None or d is None:
            self.missing = "Σ_H" if h is None else "Σ_H_des"
            return self.core.lost()
        self.missing = None
        return self.core.update(h, (d.x, d.y), d.yaw, now_s)


class VirtualTorquesStep:
    """nodes/virtual_torques's cycle: eqs. 18-24 for X_B_target in base_link and α_B; zero
    torque when an input is stale.

    The safety supervisor's limit (/safety/alpha_limit, :meth:`on_alpha_limit`) bounds α_B:
    eqs. 22-24 run on min(α_B, limit). A missing or stale limit is no limit when
    ``require_alpha_limit`` is false (a graph without the supervisor: today's behaviour, to
    the bit), and zero torque when it is true: a supervisor that is configured but silent
    (dead, or not started yet) must stop the base, never leave it unguarded.
    """

    def __init__(self, params: VirtualTorquesParams):
        self.p = params
        self.target: Input[Pose2D] = Input(params.target_timeout_s)
        self.alpha: Input[float] = Input(params.alpha_timeout_s)
        self.odom: Input[Pose2D] = Input(params.odom_timeout_s)
        self.alpha_limit: Input[float] = Input(params.alpha_limit_timeout_s)
        self.missing: list[str] = []  # the stale inputs of the last step
        self.limited = False  # the last step's α_B was cut by the safety limit

    def on_target(self, now_s: float, pose: Pose2D | None, frame_id: str = "") -> str | None:
        """X_B_target in odom (or no frame) or base_link; other frames: ignored."""
        frame = frame_id or self.p.odom_frame
        if frame not in (self.p.odom_frame, self.p.base_frame):
            return f"base target in {frame!r}: ignored"
        self.target.set(pose, now_s, frame)
        return None

    def on_alpha(self, now_s: float, alpha_b: float) -> None:
        self.alpha.set(alpha_b, now_s)

    def on_alpha_limit(self, now_s: float, limit: float) -> str | None:
        """The safety supervisor's upper bound on α_B, clamped to [0, 1]; non-finite counts
        as 0 (stop), the safe side."""
        if not math.isfinite(limit):
            self.alpha_limit.set(0.0, now_s)
            return f"non-finite /safety/alpha_limit ({limit}): treated as 0 (stop)"
        self.alpha_limit.set(min(max(limit, 0.0), 1.0), now_s)
        return None

    def on_odom(self, now_s: float, pose: Pose2D | None) -> None:
        self.odom.set(pose, now_s)

    def step(self, now_s: float) -> Triple:
        """τ_B^vir = (f_x [N], f_y [N], μ_z [N m]) in base_link; zero with a stale input (odom
        is not needed for a target given in base_link; the limit only when required)."""
        t, a, base = self.target.fresh(now_s), self.alpha.fresh(now_s), self.odom.fresh(now_s)
        limit = self.alpha_limit.fresh(now_s)
        in_base = self.target.frame_id == self.p.base_frame
        need_limit = self.p.require_alpha_limit and limit is None
        if t is None or a is None or (base is None and not in_base) or need_limit:
            lacking = (
                ("target", t is None),
                ("alpha_B", a is None),
                ("odom", base is None and not in_base),
                ("alpha_limit", need_limit),
            )
            self.missing = [n for n, lacks in lacking if lacks]
            self.limited = need_limit
            return (0.0, 0.0, 0.0)
        self.missing = []
        self.limited = limit is not None and limit < a
        if self.limited:
            a = limit
        tx, ty = (t.x, t.y) if in_base else target_in_base(base, t)
        return virtual_torques(tx, ty, a, self.p)


@dataclass(frozen=True)
class ArmMount:
    """The arm base frame's fixed pose in base_link (from the URDF)."""

    frame: str  # e.g. arm_link0
    rotation: np.ndarray  # R_base_arm (3x3)
    origin: np.ndarray  # arm base origin in base_link [m]

    @classmethod
    def from_urdf(cls, urdf_xml: str, base_frame: str, arm_frame: str) -> ArmMount:
        """Raises ValueError if ``arm_frame`` is not fixed below ``base_frame``."""
        rot, origin = urdf_fixed_transform(urdf_xml, base_frame, arm_frame)
        return cls(arm_frame, rot, origin)


class BaseAdmittanceStep:
    """nodes/base_admittance's cycle: eq. 12 on the fresh τ_B^vir and τ_B^ext.

    τ_ext: the person's wrench moved into base_link. A wrench in base_link's or the arm base's
    axes acts at the handle (``wrench_point_in_base_m``, refreshed by :meth:`on_ee_pose`);
    another frame is resolved by ``lookup`` (the node's tf2; None: no such frame, τ_ext = 0).
    """

    def __init__(
        self,
        params: BaseAdmittanceParams,
        arm: ArmMount | None = None,
        lookup: FrameLookup | None = None,
    ):
        self.p = params
        self.core = BaseAdmittance(params)
        self.arm = arm
        self.lookup = lookup
        self.vir: Input[Triple] = Input(params.input_timeout_s)
        self.ext: Input[Triple] = Input(params.wrench_timeout_s)
        self.point = np.array(params.wrench_point_in_base_m, float)  # the handle, base_link
        self.static: dict[str, tuple[np.ndarray, np.ndarray]] = {
            params.base_frame: (np.eye(3), self.point)
        }
        if arm is not None:
            self.static[arm.frame] = (arm.rotation, self.point)
        self.vir_stale = False  # the last step had no fresh τ_B^vir
        self.alpha_limit: Input[float] = Input(params.alpha_limit_timeout_s)
        self.braking = False  # the last step was a safety stop
        self.hold_in: Input[bool] = Input(params.hold_timeout_s)
        self.holding = False  # the last step was a planner hold

    def on_virtual_torques(self, now_s: float, tau: Triple, frame_id: str = "") -> str | None:
        """τ_B^vir = (f_x, f_y, μ_z) in base_link; another frame: ignored."""
        if frame_id not in (self.p.base_frame, ""):
            return f"virtual torques in {frame_id!r}: ignored"
        self.vir.set(tau, now_s)
        return None

    def on_ee_pose(self, xyz: Sequence[float], frame_id: str = "") -> None:
        """The measured handle position in the arm base frame moves the point where the hand
        pushes (for the yaw moment r × f); non-finite or another frame: ignored."""
        if self.arm is None or frame_id not in (self.arm.frame, ""):
            return
        p = np.array(xyz, float)
        if np.all(np.isfinite(p)):
            self.point[:] = self.arm.rotation @ p + self.arm.origin

    def on_wrench(
        self, now_s: float, force: Sequence[float], torque: Sequence[float], frame_id: str = ""
    ) -> str | None:
        """The person's wrench in the axes of ``frame_id`` (none: base_link) -> τ_B^ext."""
        frame = frame_id or self.p.base_frame
        pose = self.static.get(frame)
        if pose is None and self.lookup is not None:
            pose = self.lookup(frame)
        if pose is None:
            self.ext.set(None, now_s)
            return f"no transform {frame} -> {self.p.base_frame}: tau_ext = 0"
        self.ext.set(wrench_to_base(force, torque, pose[0], pose[1]), now_s)
        return None

    def on_alpha_limit(self, now_s: float, limit: float) -> None:
        """/safety/alpha_limit; a non-finite value counts as 0 (the safe side: a stop)."""
        self.alpha_limit.set(limit if math.isfinite(limit) else 0.0, now_s)

    def on_hold(self, now_s: float, hold: bool) -> None:
        """/obstacle_avoidance/hold: true while the planner holds the base (it yields to a
        person, its TTC guard stops, its band is in collision)."""
        self.hold_in.set(bool(hold), now_s)

    def hold(self, now_s: float) -> bool:
        """A planner hold: the last /obstacle_avoidance/hold is true and fresh (brake_on_hold)."""
        return self.p.brake_on_hold and bool(self.hold_in.fresh(now_s))

    def brake(self, now_s: float) -> bool:
        """A safety stop: the limit at or below stop_alpha_limit, or missing while required."""
        limit = self.alpha_limit.fresh(now_s)
        if limit is None:
            return self.p.require_alpha_limit
        return limit <= self.p.stop_alpha_limit

    def step(self, now_s: float) -> np.ndarray:
        """The commanded (v_x [m/s], v_y [m/s], ω_z [rad/s]) in base_link (eq. 12; the brake
        during a safety stop, the ramp to rest during a planner hold)."""
        tau_vir = self.vir.fresh(now_s)
        self.vir_stale = tau_vir is None
        self.braking = self.brake(now_s)
        self.holding = not self.braking and self.hold(now_s)
        return self.core.step(tau_vir, self.ext.fresh(now_s), brake=self.braking, hold=self.holding)
