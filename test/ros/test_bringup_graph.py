"""scripts/bringup on the real graph: its own roscore, every node, a short scenario.

1. The person is guided to the goal region with no collision; report.json, plots and rosbag
   are written; no process the bringup started survives it.
2. A node is SIGKILLed mid-run: the base stops and the run ends as aborted.

Both runs use real_time_factor 0 (as fast as the machine goes) to keep CI time low.
"""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
BRINGUP = ROOT / "scripts" / "bringup"
TIMEOUT_S = 60.0  # --timeout of the runs: sim seconds after the goal

SHORT_SCENARIO = """\
name: short_corridor
description: straight 2.4 m corridor, 6 m to the goal, one box to pass (bringup ROS test)
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 6.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -2.5, y0_m: -1.2, x1_m: 8.5, y1_m: -1.2}
  - {x0_m: -2.5, y0_m: 1.2, x1_m: 8.5, y1_m: 1.2}
  - {x0_m: -2.5, y0_m: -1.2, x1_m: -2.5, y1_m: 1.2}
  - {x0_m: 8.5, y0_m: -1.2, x1_m: 8.5, y1_m: 1.2}
boxes:
  - {x_m: 3.0, y_m: 0.9, size_x_m: 0.5, size_y_m: 0.4, height_m: 0.9}
pedestrians: []
reference_path_m: [[0.0, 0.0], [6.0, 0.0]]
"""

INTERFACE_KEYS = (
    "scenario subject condition reached duration_s collisions min_clearance_m "
    "outside_footprint_pct mean_abs_py_m max_abs_py_m max_hand_force_n path_length_m"
).split()


def _bringup(tmp_path: Path, out: str, *extra: str) -> tuple[subprocess.CompletedProcess, dict]:
    scenario = tmp_path / "short_corridor.yaml"
    scenario.write_text(SHORT_SCENARIO)
    env = dict(os.environ)
    for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME"):  # the bringup sets its own
        env.pop(k, None)
    cmd = [
        sys.executable,
        str(BRINGUP),
        "--scenario", str(scenario),
        "--subject", "1",
        "--planner", "obstacle_avoidance",
        "--human-pose", "legs_tracker",
        "--rtf", "0",
        "--timeout", str(TIMEOUT_S),
        "--wall-timeout", "150",
        "--out-dir", str(tmp_path / out),
        *extra,
    ]  # fmt: skip
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=240)
    report_path = tmp_path / out / "report.json"
    assert report_path.exists(), proc.stdout + proc.stderr
    return proc, json.loads(report_path.read_text())


def _no_survivors(folder: Path) -> list[int]:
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


def test_person_reaches_the_goal_region_without_collision(tmp_path):
    proc, rep = _bringup(tmp_path, "run")
    folder = tmp_path / "run"
    assert rep["outcome"] == "reached", proc.stdout + proc.stderr
    assert proc.returncode == 0
    assert proc.stdout.strip().splitlines()[-1] == str(folder.resolve())
    for k in INTERFACE_KEYS:
        assert k in rep, k
    assert rep["reached"] is True and rep["collisions"] == 0
    assert rep["min_clearance_m"] > 0.0
    # the base went the 6 m and the person came along
    assert rep["path_length_m"] > 5.0 and rep["human_path_length_m"] > 4.0
    # the base cannot be faster than base_admittance's velocity limit: the walk takes at least
    # its path length at that speed; at the planner's 0.5 m/s the 6 m take 12 s, the runs take
    # 16-20 s sim; 40 s (20 s under the timeout) leaves room for a slow start only
    vx, vy, _ = yaml.safe_load((ROOT / "config" / "base_admittance.yaml").read_text())[
        "max_velocity"
    ]
    assert rep["path_length_m"] / math.hypot(vx, vy) < rep["duration_s"] < 40.0
    # the person pulls on the handle: tens of N at the start-up and in the avoidance, never
    # the hundreds of a handle torn away (the demo's maximum is ~42 N)
    assert 5.0 < rep["max_hand_force_n"] < 140.0
    assert rep["max_abs_py_m"] < 0.5
    assert rep["message_counts"]["targets"] > 0 and rep["planner_status"] == 3  # SUCCEEDED
    for name in ("xy.png", "timeseries.png", "trace.csv", "run.bag", "resources.json"):
        assert (folder / name).stat().st_size > 0, name
    for node in ("emulator", "obstacle_avoidance", "human_guidance", "adaptive_pulling",
                 "virtual_torques", "base_admittance", "roscore", "rosbag"):  # fmt: skip
        assert (folder / "logs" / f"{node}.log").exists(), node
    assert _no_survivors(folder) == []

    import rosbag

    with rosbag.Bag(str(folder / "run.bag")) as bag:
        topics = bag.get_type_and_topic_info().topics
    for t in ("/odom", "/cmd_vel", "/ground_truth/human_pose", "/obstacle_avoidance/targets",
              "/adaptive_pulling/alpha_base"):  # fmt: skip
        assert topics[t].message_count > 0, t


def test_killed_node_stops_the_base(tmp_path):
    # virtual_torques dies once the base has moved 1.5 m: base_admittance's input goes stale
    # (input_timeout_s 0.3) and it brings the velocity to zero (stale_stop_time_s 1.0)
    proc, rep = _bringup(
        tmp_path, "kill", "--kill-node", "virtual_torques", "--kill-at", "0",
        "--kill-after-m", "1.5", "--no-plots", "--no-bag",
    )  # fmt: skip
    assert rep["outcome"] == "aborted", proc.stdout + proc.stderr
    assert proc.returncode == 1
    d = rep["node_death"]
    assert d["nodes"] == ["virtual_torques"]
    assert d["speed_at_death_mps"] > 0.1  # it was moving when the node died
    assert d["base_stopped"] is True and d["final_speed_mps"] < 0.02
    assert d["stop_time_s"] < 2.0
    assert _no_survivors(tmp_path / "kill") == []


def test_ctrl_c_stops_everything_and_still_writes_the_report(tmp_path):
    scenario = tmp_path / "short_corridor.yaml"
    scenario.write_text(SHORT_SCENARIO)
    env = {k: v for k, v in os.environ.items() if not k.startswith("ROS_")}
    out = tmp_path / "int"
    cmd = [
        sys.executable, str(BRINGUP), "--scenario", str(scenario), "--human-pose", "ground_truth",
        "--planner", "reference", "--rtf", "1", "--no-plots", "--out-dir", str(out),
    ]  # fmt: skip
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        for line in proc.stderr:  # wait until the walk has started
            if "goal sent" in line:
                break
        # a few seconds of the walk in the bag: ~170 kB per sim second of bag_topics (the demo's
        # bag), so 2 s of the walk are ~340 kB more than at the goal
        active = out / "run.bag.active"
        at_goal = active.stat().st_size if active.exists() else 0
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline and proc.poll() is None:
            if active.exists() and active.stat().st_size >= at_goal + 340_000:
                break
            time.sleep(0.1)
        assert proc.poll() is None, "the bringup ended before Ctrl-C"
        proc.send_signal(signal.SIGINT)  # what Ctrl-C in a terminal sends
        stdout, _ = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130
    assert stdout.strip().splitlines()[-1] == str(out.resolve())
    rep = json.loads((out / "report.json").read_text())
    assert rep["outcome"] == "interrupted" and rep["reached"] is False
    assert rep["duration_s"] > 1.0 and rep["samples"] > 20  # the walk until Ctrl-C is in it
    assert _no_survivors(out) == []
    assert (out / "run.bag").exists()  # rosbag closed its bag on SIGINT (no .active left)
    assert not list(out.glob("*.bag.active"))
