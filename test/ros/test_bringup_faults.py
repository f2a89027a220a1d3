"""scripts/bringup with fault events and the safety supervisor on a short corridor: the events
are recorded in report.json with their sim times, the walk resumes after each (an e-stop, the
person letting go and taking the handle again) and reaches the goal with no stall."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]

SCENARIO = """\
name: short_corridor_faults
description: straight 2.4 m corridor, 6 m to the goal, an e-stop and a let-go on the way
start: {x_m: 0.0, y_m: 0.0, yaw_rad: 0.0}
goal: {x_m: 6.0, y_m: 0.0, yaw_rad: 0.0}
walls:
  - {x0_m: -2.5, y0_m: -1.2, x1_m: 8.5, y1_m: -1.2}
  - {x0_m: -2.5, y0_m: 1.2, x1_m: 8.5, y1_m: 1.2}
  - {x0_m: -2.5, y0_m: -1.2, x1_m: -2.5, y1_m: 1.2}
  - {x0_m: 8.5, y0_m: -1.2, x1_m: 8.5, y1_m: 1.2}
boxes: []
pedestrians: []
reference_path_m: [[0.0, 0.0], [6.0, 0.0]]
events:
  - {kind: e_stop, after_m: 1.0, duration_s: 1.0}
  # sim s after the goal: the walk is under way by 9 s (about 2.5 m; it starts within ~2 s),
  # the supervisor stops the base once the person has fallen 0.7 m behind the handle, and the
  # person walks back to it at the regrasp
  - {kind: let_go, at_s: 9.0}
  - {kind: regrasp, at_s: 14.0}
"""


def test_faults_are_recorded_and_the_walk_resumes_to_the_goal(tmp_path):
    scenario = tmp_path / "short_corridor_faults.yaml"
    scenario.write_text(SCENARIO)
    env = {k: v for k, v in os.environ.items()
           if k not in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")}  # fmt: skip
    out = tmp_path / "run"
    cmd = [sys.executable, str(ROOT / "scripts" / "bringup"), "--scenario", str(scenario),
           "--subject", "3", "--safety-supervisor", "--rtf", "0", "--timeout", "80",
           "--wall-timeout", "150", "--no-bag", "--no-plots", "--out-dir", str(out)]  # fmt: skip
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=240)
    rep = json.loads((out / "report.json").read_text())
    assert rep["outcome"] == "reached", proc.stdout + proc.stderr[-3000:]
    assert rep["collisions"] == 0 and rep["safety_supervisor"] is True
    ev = {e["kind"]: e for e in rep["events"]}
    assert list(ev) == ["e_stop", "let_go", "regrasp"]
    assert ev["e_stop"]["travelled_m"] == pytest.approx(1.0, abs=0.01)
    assert ev["let_go"]["travelled_m"] > ev["e_stop"]["travelled_m"]  # let go while walking
    assert ev["e_stop"]["end_s"] - ev["e_stop"]["t_s"] == pytest.approx(1.0, abs=0.002)
    # the person let go and took the handle again (both ended, at the grasp)
    assert ev["let_go"]["end_s"] is not None
    assert ev["let_go"]["end_s"] == ev["regrasp"]["end_s"] > ev["regrasp"]["t_s"]
    for e in rep["events"]:
        assert e["after_goal_s"] == pytest.approx(e["t_s"] - rep["goal_sent_sim_s"])
    # the supervisor saw both: the e-stop at once, the released grip once the person fell behind
    stops = rep["safety_stops"]
    estop = [s for s in stops if s["reason"] == "estop"]
    assert len(estop) == 1 and abs(estop[0]["start_s"] - ev["e_stop"]["t_s"]) < 0.2
    assert any("grip released" in s["reason"] for s in stops)
    assert rep["stalls"]["count"] == 0
    # the base was still during the e-stop's second half and moved on after the grasp
    rows = list(csv.DictReader(open(out / "trace.csv")))
    t = [float(r["t_s"]) for r in rows]
    xy = [(float(r["base_x_m"]), float(r["base_y_m"])) for r in rows]

    def moved(t0: float, t1: float) -> float:
        i = min(range(len(t)), key=lambda k: abs(t[k] - t0))
        j = min(range(len(t)), key=lambda k: abs(t[k] - t1))
        return math.dist(xy[i], xy[j])

    assert moved(ev["e_stop"]["t_s"] + 0.5, ev["e_stop"]["end_s"]) < 0.05
    assert moved(ev["regrasp"]["end_s"], ev["regrasp"]["end_s"] + 6.0) > 0.5
