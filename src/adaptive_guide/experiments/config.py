"""Parameters of the experiments (config/experiment.yaml); docs/experiments.md explains them."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from adaptive_guide.params import load_yaml, param
from adaptive_guide.robot_description import PACKAGE_ROOT

CONFIG_PATH = PACKAGE_ROOT / "config" / "experiment.yaml"
CONDITIONS = ("adaptive", "baseline")


@dataclass(frozen=True)
class ValidationParams:
    """The validation study (paper Sec. III-B): a predefined trajectory, no planner."""

    scenario: str = "open_lab"
    waypoints_m: list[list[float]] = param(
        [[0.0, 0.0], [4.0, 0.0], [4.0, 3.0], [9.0, 3.0]], lo=-1e4, hi=1e4
    )
    corner_radius_m: float = param(1.0, lo=0.0, hi=20.0)
    target_spacing_m: float = param(0.10, lo=0.01, hi=1.0)
    subjects: list[int] = param(list(range(1, 13)), lo=1, hi=12)
    conditions: list[str] = param(["adaptive", "baseline"])
    order_seed: int = param(2024, lo=0)
    seed: int = param(0, lo=0)
    drift_scale: float = param(1.0, lo=0.0, hi=20.0)
    drift_sweep: list[float] = param([1.0, 2.0, 4.0], lo=0.0, hi=20.0)

    def __post_init__(self) -> None:
        if len(self.waypoints_m) < 2 or any(len(w) != 2 for w in self.waypoints_m):
            raise ValueError("waypoints_m needs at least 2 [x, y] pairs")
        bad = [c for c in self.conditions if c not in CONDITIONS]
        if bad:
            raise ValueError(f"conditions: {bad[0]!r} is not one of {CONDITIONS}")


@dataclass(frozen=True)
class TrialParams:
    """How one trial is run and measured. Its end (the goal region) is config/goal_region.yaml's,
    shared with the ROS lane (adaptive_guide.evaluation.judge)."""

    timeout_s: float = param(120.0, lo=1.0, hi=3600.0)
    settle_s: float = param(0.5, lo=0.0, hi=10.0)
    record_rate_hz: float = param(50.0, lo=1.0, hi=1000.0)
    clearance_rate_hz: float = param(10.0, lo=0.1, hi=1000.0)
    person_radius_m: float = param(0.20, lo=0.0, hi=1.0)
    contact_m: float = param(0.0, lo=-1.0, hi=1.0)
    # the impedance ellipsoid's axes: "equilibrium_motion" = the controller's own eq. 6
    # (a_x from the equilibrium's motion in arm_link0), "base" = frozen at the initial basis,
    # i.e. a_x along the base's x axis (workaround, docs/experiments.md)
    impedance_axes: str = "equilibrium_motion"

    def __post_init__(self) -> None:
        if self.impedance_axes not in ("equilibrium_motion", "base"):
            raise ValueError("impedance_axes must be 'equilibrium_motion' or 'base'")


@dataclass(frozen=True)
class PocParams:
    """The proof of concept (paper Sec. III-C): the corridor with the obstacle avoidance on."""

    scenario: str = "corridor_two_turns"
    subjects: list[int] = param(list(range(1, 13)), lo=1, hi=12)
    condition: str = "adaptive"
    seed: int = param(0, lo=0)
    timeout_s: float = param(180.0, lo=1.0, hi=3600.0)
    pedestrian_waypoints_m: list[list[float]] = param([[11.0, 7.0], [11.0, 5.0]], lo=-1e4, hi=1e4)
    pedestrian_speed_mps: float = param(0.8, lo=0.0, hi=3.0)
    pedestrian_start_delay_s: float = param(33.0, lo=0.0, hi=1e4)
    pedestrian_loop: bool = False


@dataclass(frozen=True)
class ExperimentParams:
    """config/experiment.yaml."""

    validation: ValidationParams = field(default_factory=ValidationParams)
    short_waypoints_m: list[list[float]] = param(
        [[0.0, 0.0], [2.5, 0.0], [2.5, 2.0]], lo=-1e4, hi=1e4
    )
    trial: TrialParams = field(default_factory=TrialParams)
    poc: PocParams = field(default_factory=PocParams)


def load_experiment_params(path: str | Path | None = None) -> ExperimentParams:
    """config/experiment.yaml (or ``path``); ParamError names a bad key."""
    return load_yaml(ExperimentParams, path or CONFIG_PATH, strict=False)
