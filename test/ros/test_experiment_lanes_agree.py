"""A trial through the full ROS graph (scripts/bringup) and the same trial in the in-process
lane agree on their figures within adaptive_guide.experiments.compare.TOLERANCES.

Both: open_lab, subject 1, adaptive, seed 1, the short predefined trajectory of
config/experiment.yaml (one 90 deg turn), Σ_H from the ground truth (the ROS legs_tracker
node does not lock onto the person yet, see docs/experiments.md), the bringup's end condition.
The graph runs at real-time factor 1: at 0 (flat out) the nodes' sim-time timers fall behind
on a loaded machine and the closed loop changes from run to run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys

from adaptive_guide.experiments.compare import (
    compare_reports,
    departure_duration_s,
    in_process_twin,
    ros_trace_csv,
)
from adaptive_guide.experiments.lane import default_targets
from adaptive_guide.robot_description import PACKAGE_ROOT


def test_ros_graph_and_in_process_lane_agree(tmp_path):
    targets = default_targets(short=True)
    csv = tmp_path / "targets.csv"
    csv.write_text("".join(f"{t.x:.4f}, {t.y:.4f}, {t.yaw:.5f}\n" for t in targets))
    out = tmp_path / "ros"
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run(
        [sys.executable, str(PACKAGE_ROOT / "scripts" / "bringup"), "--scenario", "open_lab",
         "--subject", "1", "--seed", "1", "--condition", "adaptive", "--planner", str(csv),
         "--human-pose", "ground_truth", "--rtf", "1", "--no-bag", "--no-plots",
         "--timeout", "90", "--out-dir", str(out), "-q"],
        capture_output=True, text=True, timeout=600, env=env, cwd=PACKAGE_ROOT,
    )  # fmt: skip
    assert proc.returncode == 0, (proc.stdout[-2000:], proc.stderr[-2000:])
    ros = json.loads((out / "report.json").read_text())
    ros["departure_duration_s"] = departure_duration_s(*ros_trace_csv(out / "trace.csv"))
    twin = in_process_twin(ros, [(t.x, t.y) for t in targets], seed=1, timeout_s=90.0)
    checks = compare_reports(twin, ros)
    bad = [c for c in checks if not c.ok]
    assert {c.figure for c in checks} >= {"reached", "mean_abs_py_m", "departure_duration_s"}
    assert not bad, bad
