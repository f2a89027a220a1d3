"""scripts/bringup --patrol random on the real graph (~30 s): two random goals on open_lab's map
(config/maps/open_lab.yaml), the legs tracker and the planner node, real_time_factor 0.

Every goal is the one the picker chooses without ROS for the same seed, reached in turn (the
planner's success and the person in the goal region), with its time and path length in
report.json; no contact, no stall, exit code 0, no process left behind.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.patrol import plan_patrol
from adaptive_guide.bringup.planning import plan_nodes
from adaptive_guide.emulator.scenario import load_scenario, scenario_path

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
BRINGUP = ROOT / "scripts" / "bringup"
# seed 3: both goals leave within 1.4 rad of the arrival heading (a turn on the spot of
# ~180 deg is a known way to lose the person: docs/bringup.md, "Random patrols")
SEED = 3


def _alive(folder: Path) -> list[int]:
    """PIDs the bringup started that still run (zombies do not count)."""
    alive = []
    for pid in json.loads((folder / "logs" / "pids.json").read_text()).values():
        try:
            with open(f"/proc/{pid}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] != "Z":
                    alive.append(pid)
        except FileNotFoundError:
            pass
    return alive


def test_random_patrol_reaches_both_goals(tmp_path):
    env = dict(os.environ)
    for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME"):  # the bringup sets its own
        env.pop(k, None)
    out = tmp_path / "patrol"
    cmd = [
        sys.executable, str(BRINGUP), "--scenario", "open_lab", "--subject", "1",
        "--patrol", "random", "--goals", "2", "--seed", str(SEED), "--rtf", "0",
        "--wall-timeout", "150", "--no-bag", "--no-plots", "--out-dir", str(out),
    ]  # fmt: skip
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=240)
    log = proc.stdout + proc.stderr
    rep = json.loads((out / "report.json").read_text())
    assert rep["outcome"] == "reached", log
    assert proc.returncode == 0 and rep["reason"] == "patrol: all 2 goals reached"

    # the goals are the picker's for this seed (reproducible without ROS)
    cfg = BringupParams(scenario="open_lab", seed=SEED)
    scenario = load_scenario("open_lab")
    specs, _ = plan_nodes(cfg, scenario_path("open_lab"), scenario, tmp_path)
    plan = plan_patrol("random", specs, scenario, 2, SEED, cfg.random_patrol)
    assert rep["patrol_plan"]["goals"] == [list(g) for g in plan.goals]

    goals = rep["patrol_goals"]
    assert rep["goals_total"] == 2 and [g["index"] for g in goals] == [0, 1]
    prev_end = None
    for g, planned in zip(goals, plan.picked, strict=True):
        assert g["reached"] and g["outcome"] == "reached", g
        # the base walked at least the straight line and not much more than the plan
        assert 0.8 * g["straight_m"] < g["path_length_m"] < 1.5 * planned.path_length_m + 1.0
        # a guided walk at <= 0.5 m/s: at least the path at that speed, within its budget
        assert g["path_length_m"] / 0.5 < g["duration_s"] < g["budget_s"]
        assert g["contacts"] == 0 and g["stalls"] == 0
        if prev_end is not None:  # the next goal went out when the last was reached
            assert g["sent_s"] == pytest.approx(prev_end)
        prev_end = g["end_s"]
    # the run's figures cover the whole patrol
    total = sum(g["path_length_m"] for g in goals)
    assert rep["path_length_m"] == pytest.approx(total, rel=0.05)
    assert rep["collisions"] == 0 and rep["contacts"] == [] and rep["stalls"]["count"] == 0
    assert math.isfinite(rep["min_clearance_m"]) and rep["min_clearance_m"] > 0.0
    assert "2 of 2 goals reached" in proc.stdout
    assert _alive(out) == []
