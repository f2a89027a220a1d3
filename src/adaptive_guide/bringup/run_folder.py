"""The run folder runs/<run-id>/ of one bringup (docs/bringup.md), ROS-free.

runs/<id>/report.json      the run's figures (INTERFACES.md "Run reports" keys and more)
runs/<id>/summary.txt      the summary printed at the end
runs/<id>/xy.png           XY trajectories (paper Fig. 4 / Fig. 7 left)
runs/<id>/timeseries.png   p_sat, k_ŷ, α_B and |p_y| over time (paper Fig. 5, Fig. 4c)
runs/<id>/trace.csv        the sampled RunTrace behind report and plots
runs/<id>/run.bag          rosbag of the key topics (record_bag)
runs/<id>/resources.json   CPU and resident memory per process over the run
runs/<id>/params/          the parameters each node was given (YAML) and bringup.yaml
runs/<id>/logs/            one log per process (<node>.log, roscore.log, rosbag.log),
                           logs/ros/ = ROS_LOG_DIR, logs/pids.json
"""

from __future__ import annotations

import datetime as _dt
import re
from dataclasses import dataclass
from pathlib import Path

from adaptive_guide.robot_description import PACKAGE_ROOT

RUNS_DIR = PACKAGE_ROOT / "runs"


def make_run_id(
    scenario: str, subject: int, condition: str, now: _dt.datetime | None = None
) -> str:
    """``YYYYmmdd-HHMMSS-<scenario>-s<subject>-<condition>`` (UTC), safe as a folder name."""
    now = now or _dt.datetime.now(_dt.UTC)
    stem = Path(scenario).stem if scenario.endswith((".yaml", ".yml")) else scenario
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", stem)
    return f"{now:%Y%m%d-%H%M%S}-{safe}-s{subject}-{condition}"


@dataclass(frozen=True)
class RunFolder:
    root: Path

    @classmethod
    def create(cls, run_id: str | None, out_dir: Path | None, default_id: str) -> RunFolder:
        """``out_dir`` if given, else runs/<run_id or default_id>; refuses a non-empty one."""
        root = Path(out_dir) if out_dir else RUNS_DIR / (run_id or default_id)
        if root.exists() and any(root.iterdir()):
            raise FileExistsError(f"run folder {root} exists and is not empty")
        f = cls(root.resolve())
        for d in (f.root, f.logs, f.ros_logs, f.params):
            d.mkdir(parents=True, exist_ok=True)
        return f

    @property
    def run_id(self) -> str:
        return self.root.name

    @property
    def logs(self) -> Path:
        return self.root / "logs"

    @property
    def ros_logs(self) -> Path:
        return self.logs / "ros"

    @property
    def params(self) -> Path:
        return self.root / "params"

    @property
    def report(self) -> Path:
        return self.root / "report.json"

    @property
    def summary(self) -> Path:
        return self.root / "summary.txt"

    @property
    def bag(self) -> Path:
        return self.root / "run.bag"

    @property
    def xy_plot(self) -> Path:
        return self.root / "xy.png"

    @property
    def time_plot(self) -> Path:
        return self.root / "timeseries.png"

    @property
    def trace_csv(self) -> Path:
        return self.root / "trace.csv"

    @property
    def resources(self) -> Path:
        return self.root / "resources.json"

    @property
    def pids(self) -> Path:
        return self.logs / "pids.json"
