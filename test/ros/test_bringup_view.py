"""scripts/bringup --rviz-snapshot (issue 15 items 3, 5): rviz under Xvfb draws the walk into
<run>/rviz.png, and while the run is up no process of the bringup (the bringup itself, roscore,
every node, robot_state_publisher, rviz, Xvfb) listens beyond loopback.

One short run (open corridor, 4 s sim after the goal, about 20 s)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from adaptive_guide.bringup.sockets import graph_listeners, non_loopback
from adaptive_guide.bringup.viewer import rviz_env_ok

pytestmark = [
    pytest.mark.ros,
    pytest.mark.skipif(not rviz_env_ok(), reason="rviz and Xvfb not installed (scripts/setup)"),
]

ROOT = Path(__file__).resolve().parents[2]
# the chassis' material in urdf/adaptive_guide.urdf: rgba 1.0 0.45 0.0 (lit from above)
ORANGE_MIN_PX = 800  # the base is 0.978 x 0.615 m: ~2900 px at guide.rviz's 70 px/m


def orange_mask(rgb: np.ndarray) -> np.ndarray:
    r, g, b = (rgb[..., i].astype(int) for i in range(3))
    return (r > 190) & (g > 60) & (g < 160) & (b < 60)


def test_orange_mask_picks_the_chassis_colour_only():
    px = np.array([[[255, 115, 0], [230, 104, 0], [255, 255, 127], [255, 0, 0], [40, 40, 40]]])
    assert orange_mask(px).tolist() == [[True, True, False, False, False]]


@pytest.fixture(scope="module")
def view_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("view")
    out = tmp / "run"
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_MASTER_URI", "ROS_IP")}
    cmd = [sys.executable, str(ROOT / "scripts" / "bringup"), "--scenario", "open_lab",
           "--timeout", "4", "--no-bag", "--no-plots", "--rviz-snapshot", "2",
           "--wall-timeout", "150", "--out-dir", str(out)]  # fmt: skip
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    listeners, seen = [], False
    deadline = time.monotonic() + 150
    try:
        # while the walk runs: every listening socket of the bringup's process tree
        while proc.poll() is None and time.monotonic() < deadline:
            if any("goal sent" in ln for ln in lines) and not seen:
                time.sleep(1.0)  # rviz and every node are up by now
                pids = json.loads((out / "logs" / "pids.json").read_text())
                listeners = graph_listeners([proc.pid, *pids.values()])
                seen = True
            time.sleep(0.2)
        proc.wait(timeout=max(1.0, deadline - time.monotonic()))
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    reader.join(timeout=5.0)
    return {"out": out, "listeners": listeners, "seen": seen, "log": "".join(lines),
            "pids": json.loads((out / "logs" / "pids.json").read_text())}  # fmt: skip


def test_rviz_snapshot_draws_the_robot(view_run):
    png = view_run["out"] / "rviz.png"
    assert png.exists(), view_run["log"][-3000:]
    rgb = np.asarray(Image.open(png).convert("RGB"))
    assert rgb.shape == (720, 1024, 3)
    # not blank: many colours, and no single colour fills the picture
    colours, counts = np.unique(rgb.reshape(-1, 3), axis=0, return_counts=True)
    assert len(colours) > 50 and counts.max() < 0.8 * rgb.shape[0] * rgb.shape[1]
    # the robot model's colour, as a blob the size of the chassis
    n = int(orange_mask(rgb).sum())
    assert n >= ORANGE_MIN_PX, n


def test_no_process_of_the_bringup_listens_beyond_loopback(view_run):
    assert view_run["seen"], view_run["log"][-3000:]
    socks = view_run["listeners"]
    commands = " ".join(s.command for s in socks)
    for name in ("rosmaster", "rosout", "robot_state_publisher", "rviz", "scripts/bringup"):
        assert name in commands, (name, commands)
    assert non_loopback(socks) == [], non_loopback(socks)
    assert any(k.startswith("xvfb_") for k in view_run["pids"])  # Xvfb ran, with no TCP port
