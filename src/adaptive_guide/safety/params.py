"""config/safety_supervisor.yaml as typed, validated dataclasses (adaptive_guide.params)."""

from __future__ import annotations

from dataclasses import dataclass

from adaptive_guide import robot_description as rd
from adaptive_guide.params import param

POLICIES = ("slow", "stop", "off")  # what an active check does to the α_B limit


def _check_policy(owner: str, policy: str) -> None:
    if policy not in POLICIES:
        raise ValueError(f"{owner}.policy: {policy!r} is not one of {', '.join(POLICIES)}")


@dataclass(frozen=True)
class CheckParams:
    """One check's policy and hysteresis: it trips once its condition has held for ``on_s``
    and releases once the condition has been gone (its release condition held) for ``off_s``."""

    policy: str = param("stop")  # slow | stop | off
    on_s: float = param(0.0, lo=0.0, hi=60.0)
    off_s: float = param(0.5, lo=0.0, hi=60.0)

    def __post_init__(self) -> None:
        _check_policy("check", self.policy)


@dataclass(frozen=True)
class SourceParams:
    """A topic that must keep arriving: silent for ``timeout_s`` (or never seen) -> the policy;
    released once it has arrived again for ``off_s``. Scans, odom, /human_pose, ee_wrench,
    targets, and the outputs of the nodes that must not go silent."""

    name: str = param()
    topic: str = param()
    timeout_s: float = param(0.5, lo=0.0, hi=60.0, lo_open=True)
    policy: str = param("stop")
    off_s: float = param(0.3, lo=0.0, hi=60.0)

    def __post_init__(self) -> None:
        _check_policy(self.name, self.policy)


@dataclass(frozen=True)
class SafetySupervisorParams:
    """config/safety_supervisor.yaml."""

    rate_hz: float = param(50.0, lo=1.0, hi=1000.0)  # checks and /safety/alpha_limit
    # /diagnostics at this period, and at once when a check's level changes
    diagnostics_period_s: float = param(1.0, lo=0.0, hi=60.0, lo_open=True)
    slow_alpha_limit: float = param(0.3, lo=0.0, hi=1.0)  # the limit while a slow check is on
    # the limit moves toward its target at most this fast [1/s] (docs/safety.md: the stop)
    ramp_down_per_s: float = param(10.0, lo=0.0, hi=1000.0, lo_open=True)
    ramp_up_per_s: float = param(0.5, lo=0.0, hi=1000.0, lo_open=True)
    sources: list[SourceParams] = param([])
    # /legs_tracker/status: lost, searching or none yet; coasting for longer than its on_s
    tracker_lost: CheckParams = param(CheckParams("stop", 0.0, 0.5))
    tracker_coasting: CheckParams = param(CheckParams("slow", 1.0, 0.3))
    # grip released: |hand force| below grip_force_n while Σ_H is farther than
    # grip_distance_m from the handle (the person let go and is not at the handle)
    grip_released: CheckParams = param(CheckParams("stop", 0.2, 0.5))
    grip_force_n: float = param(2.0, lo=0.0, hi=100.0)
    grip_distance_m: float = param(0.7, lo=0.0, hi=10.0, lo_open=True)
    # hand force over the limit: trips above hand_force_limit_n, releases below
    # hand_force_release_n (value hysteresis on top of the time hysteresis)
    hand_force: CheckParams = param(CheckParams("slow", 0.0, 1.0))
    hand_force_limit_n: float = param(120.0, lo=0.0, hi=1000.0, lo_open=True)
    hand_force_release_n: float = param(100.0, lo=0.0, hi=1000.0)
    # the person stands (safety/person_motion.py): armed after person_walk_arm_s of Σ_H faster
    # than person_walking_speed_mps with the base faster than person_stopped_base_speed_mps;
    # on while Σ_H is slower than person_stopped_speed_mps and than person_stopped_ratio x the
    # base's speed, the base faster than person_stopped_base_speed_mps (speeds over
    # person_speed_window_s); held until Σ_H is faster than person_walking_speed_mps again, then
    # off_s
    person_stopped: CheckParams = param(CheckParams("stop", 0.04, 0.2))
    person_stopped_speed_mps: float = param(0.12, lo=0.0, hi=2.0)
    person_stopped_ratio: float = param(0.5, lo=0.0, hi=1.0, lo_open=True)
    person_walking_speed_mps: float = param(0.15, lo=0.0, hi=2.0, lo_open=True)
    person_stopped_base_speed_mps: float = param(0.15, lo=0.0, hi=2.0)
    person_speed_window_s: float = param(0.2, lo=0.0, hi=5.0, lo_open=True)
    person_walk_arm_s: float = param(1.0, lo=0.0, hi=60.0)
    # ... or until the base has stood this long [s] (then it tries again, still armed)
    person_stopped_patience_s: float = param(2.0, lo=0.0, hi=600.0)
    # the person steps aside (safety/person_motion.py SideStepCue): Σ_H's velocity (over
    # person_speed_window_s) across the direction from Σ_H to the handle faster than
    # side_step_speed_mps [m/s]; held until slower than side_step_release_mps, then off_s
    person_side_step: CheckParams = param(CheckParams("stop", 0.04, 0.5))
    side_step_speed_mps: float = param(0.3, lo=0.0, hi=5.0, lo_open=True)
    side_step_release_mps: float = param(0.15, lo=0.0, hi=5.0)
    # the values the content checks use are fresh for this long (silence: the sources' checks)
    input_timeout_s: float = param(0.5, lo=0.0, hi=60.0, lo_open=True)
    # a source is silent when its last message is timeout_s older than the newest message of any
    # source (the streams that still come), or this much older than the clock [s] (all silent,
    # or a timeout longer than this): a supervisor whose callbacks lag the clock on a loaded
    # machine sees every stream late at once, which is not a dropout
    clock_timeout_s: float = param(0.5, lo=0.0, hi=60.0, lo_open=True)
    base_frame: str = param("base_link")
    odom_frame: str = param("odom")
    arm_frame: str = param("arm_link0")
    # the handle in base_link when no fresh ee_pose: ee_link in the default posture [m]
    nominal_handle_in_base_m: list[float] = param([-rd.HANDLE_DISTANCE_M, 0.0], lo=-5.0, hi=5.0)

    def __post_init__(self) -> None:
        if self.hand_force_release_n > self.hand_force_limit_n:
            raise ValueError("hand_force_release_n must be <= hand_force_limit_n")
        if self.side_step_release_mps > self.side_step_speed_mps:
            raise ValueError("side_step_release_mps must be <= side_step_speed_mps")
        if self.person_stopped_speed_mps >= self.person_walking_speed_mps:
            raise ValueError("person_stopped_speed_mps must be < person_walking_speed_mps")
        if len(self.nominal_handle_in_base_m) != 2:
            raise ValueError("nominal_handle_in_base_m needs 2 values (x, y)")
        names = [s.name for s in self.sources]
        if len(set(names)) != len(names):
            raise ValueError(f"sources: duplicate names in {names}")
