"""scripts/bringup --rviz-snapshot (issue 15 items 3, 5): rviz under Xvfb draws the walk into
<run>/rviz.png, while the run is up no process of the bringup (the bringup itself, roscore,
every node, robot_state_publisher, rviz, Xvfb) listens beyond loopback, and tf holds
map -> base_link (nodes/map_odom's map -> odom, the emulator's odom -> base_link). Then
``--ros-ip`` with this machine's own network address: every node advertises that address,
every listening socket of the graph accepts a connection on it, and a client on that address
gets the graph's /odom and tf.

Two short runs (open lab, 4 and 10 s sim after the goal, about 25 s each); the second one
with --rviz on a desktop of its own (Xvfb, DISPLAY set): every display of guide.rviz has what
its status needs and rviz logs no error."""

from __future__ import annotations

import ipaddress
import json
import math
import os
import re
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from launch_probe import assert_one_parent_per_tf_frame  # beside this file
from PIL import Image

from adaptive_guide.bringup.sockets import graph_listeners, local_ipv4, non_loopback
from adaptive_guide.bringup.viewer import (
    FIRST_DISPLAY,
    _display_free,
    rviz_env_ok,
    rviz_log_errors,
)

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


def run_bringup(
    out: Path,
    args: list[str],
    probe_ip: str = "127.0.0.1",
    env_extra: dict[str, str] | None = None,
    probe_args: tuple[str, ...] = (),
    expect: tuple[str, ...] = ("rosmaster", "rosout", "robot_state_publisher"),
) -> dict:
    """scripts/bringup on open_lab with ``args``; once the goal is sent: the listening sockets
    of its process tree (and those refusing a connection on ``probe_ip``), the nodes' URIs and
    launch_probe.py's tf (map -> base_link) as a client of its master on ``probe_ip``."""
    env = {k: v for k, v in os.environ.items() if k not in ("ROS_MASTER_URI", "ROS_IP")}
    env.update(env_extra or {})
    cmd = [sys.executable, str(ROOT / "scripts" / "bringup"), "--scenario", "open_lab",
           "--no-bag", "--no-plots", "--wall-timeout", "150", "--out-dir", str(out),
           *args]  # fmt: skip
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    listeners, seen, uris, refused = [], False, {}, []
    probe, penv = None, None
    deadline = time.monotonic() + 150
    try:
        while proc.poll() is None and time.monotonic() < deadline:
            m = re.search(r"roscore on [\d.]+:(\d+)", "".join(lines))
            if m and probe is None:
                # a client of the run's master from the start (a loaded machine is slow to
                # start one): tf map -> base_link once /odom flows
                penv = {**env, "ROS_MASTER_URI": f"http://{probe_ip}:{m.group(1)}",
                        "ROS_IP": probe_ip, "ROS_HOSTNAME": probe_ip}  # fmt: skip
                probe = subprocess.Popen(
                    [sys.executable, str(Path(__file__).with_name("launch_probe.py")),
                     "--no-diag", "--timeout-s", "60", *probe_args],
                    env=penv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                )  # fmt: skip
            # while the walk runs: every listening socket of the bringup's process tree
            if any("goal sent" in ln for ln in lines) and not seen:
                # every node is up by now; on a loaded machine a C++ node (rviz,
                # robot_state_publisher) may still be opening its ports: list again until
                # each expected process listens (or 20 s)
                until = time.monotonic() + 20.0
                while True:
                    time.sleep(1.0)
                    pids = json.loads((out / "logs" / "pids.json").read_text())
                    listeners = graph_listeners([proc.pid, *pids.values()])
                    commands = " ".join(s.command for s in listeners)
                    if all(n in commands for n in expect) or time.monotonic() > until:
                        break
                seen = True
                uris = node_uris(penv["ROS_MASTER_URI"])
                refused = [s for s in listeners if not accepts(probe_ip, s.port)]
            time.sleep(0.2)
        proc.wait(timeout=max(1.0, deadline - time.monotonic()))
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    tf = None
    if probe is not None:
        try:
            so, se = probe.communicate(timeout=90)
        except subprocess.TimeoutExpired:
            probe.kill()
            so, se = probe.communicate()
        if probe.returncode == 0:
            tf = json.loads(so.strip().splitlines()[-1])
        else:
            lines.append(se[-2000:])
    reader.join(timeout=5.0)
    return {"out": out, "listeners": listeners, "seen": seen, "log": "".join(lines),
            "pids": json.loads((out / "logs" / "pids.json").read_text()), "tf": tf,
            "uris": uris, "refused": refused}  # fmt: skip


def accepts(ip: str, port: int) -> bool:
    """Does ``ip:port`` accept a TCP connection?"""
    try:
        socket.create_connection((ip, port), timeout=5.0).close()
    except OSError:
        return False
    return True


def node_uris(master_uri: str) -> dict[str, str]:
    """Every registered node's XML-RPC URI, as the master hands it out."""
    import rosgraph

    m = rosgraph.Master("/test_bringup_view", master_uri=master_uri)
    pubs, subs, _srv = m.getSystemState()
    names = {n for _t, ns in pubs + subs for n in ns}
    return {n: m.lookupNode(n) for n in sorted(names)}


@pytest.fixture(scope="module")
def view_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("view") / "run"
    args = ["--timeout", "4", "--rviz-snapshot", "2"]
    return run_bringup(out, args, expect=("rosmaster", "rosout", "robot_state_publisher", "rviz"))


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


def assert_map_to_base_link(tf: dict | None, log: str) -> None:
    assert tf is not None, log[-3000:]
    mb = tf["map_base"]
    assert mb["map_odom_xyz_m"] == [0.0, 0.0, 0.0] and mb["map_odom_qzw"] == [0.0, 1.0]
    # map -> base_link = /odom's pose (to 1 mm: tf interpolates between the emulator's samples)
    assert math.dist(mb["tf_xy_m"], mb["odom_xy_m"]) < 1e-3


def test_tf_holds_map_to_base_link_in_the_bringup_graph(view_run):
    assert_map_to_base_link(view_run["tf"], view_run["log"])


def test_every_tf_frame_has_one_parent_in_the_bringup_graph(view_run):
    assert view_run["tf"] is not None, view_run["log"][-3000:]
    assert_one_parent_per_tf_frame(view_run["tf"]["tf_parents"])


ADDR = local_ipv4()


def _ipv4_text(address: str) -> str:
    """``address``, an IPv6 socket's IPv4-mapped one (::ffff:a.b.c.d) as the IPv4 it takes."""
    ip = ipaddress.ip_address(address)
    return str(getattr(ip, "ipv4_mapped", None) or ip)


@pytest.fixture(scope="module")
def x_display():
    """An Xvfb display of this test (no TCP port), stopped by its PID: a desktop for --rviz."""
    n = next(k for k in range(FIRST_DISPLAY + 20, FIRST_DISPLAY + 60) if _display_free(k))
    proc = subprocess.Popen(
        ["Xvfb", f":{n}", "-screen", "0", "1280x900x24", "-nolisten", "tcp"],
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 20.0
        while not Path(f"/tmp/.X11-unix/X{n}").exists():
            assert proc.poll() is None and time.monotonic() < deadline, f"Xvfb :{n} did not start"
            time.sleep(0.1)
        yield f":{n}"
    finally:
        proc.terminate()
        proc.wait(timeout=10)


@pytest.fixture(scope="module")
def ros_ip_run(tmp_path_factory, x_display):
    """--ros-ip ADDR with --rviz on a desktop (this test's Xvfb, DISPLAY set)."""
    if ADDR is None:
        pytest.skip("this machine has no non-loopback IPv4 address")
    out = tmp_path_factory.mktemp("ros_ip") / "run"
    env = {"DISPLAY": x_display, "LIBGL_ALWAYS_SOFTWARE": "1"}
    args = ["--timeout", "10", "--ros-ip", ADDR, "--rviz"]
    expect = ("rosmaster", "rosout", "robot_state_publisher", "rviz")
    return run_bringup(
        out, args, probe_ip=ADDR, env_extra=env, probe_args=("--displays",), expect=expect
    )


def test_ros_ip_puts_the_graph_on_that_address(ros_ip_run):
    run = ros_ip_run
    assert run["seen"], run["log"][-3000:]
    assert f"roscore on {ADDR}:" in run["log"]
    # every node of the graph (and the bringup's monitor) advertises the address asked for
    uris = run["uris"]
    for name in ("/rosout", "/emulator", "/obstacle_avoidance", "/robot_state_publisher",
                 "/map_odom", "/speech"):  # fmt: skip
        assert name in uris, sorted(uris)
    hosts = {n: u.split("//", 1)[1].rsplit(":", 1)[0] for n, u in uris.items()}
    assert set(hosts.values()) == {ADDR}, hosts
    # every listening socket is on that address alone (the bind shim: not on every interface,
    # none loopback-only), and each accepts a connection on ADDR
    socks = run["listeners"]
    commands = " ".join(s.command for s in socks)
    for name in ("rosmaster", "rosout", "robot_state_publisher", "scripts/bringup", "rviz"):
        assert name in commands, (name, commands)
    assert {_ipv4_text(s.address) for s in socks} == {ADDR}, [
        (s.command[:40], s.address, s.port) for s in socks
    ]
    assert run["refused"] == [], [(s.command[:40], s.port) for s in run["refused"]]
    # a client on that address gets /odom and tf from the graph
    assert_map_to_base_link(run["tf"], run["log"])


def test_rviz_window_shows_every_display_without_an_error(ros_ip_run):
    """--rviz on a desktop: rviz loads config/rviz/guide.rviz against the graph and logs no
    error (its status bar's errors are logged), and every display has what its status needs:
    a message of its type on its topic in a frame tf puts into the fixed frame (odom; the map
    and costmap through map -> odom), the robot model its URDF and a tf for every link."""
    run = ros_ip_run
    log = (run["out"] / "logs" / "rviz.log").read_text(errors="replace")
    assert "rviz version" in log and "OpenGL device" in log, log[-2000:]  # it drew
    assert rviz_log_errors(log) == [], rviz_log_errors(log)
    tf = run["tf"]
    assert tf is not None, run["log"][-3000:]
    bad = {n: d for n, d in tf["displays"].items()
           if d["type"] != d["expected"] or not d["received"] or not d["tf_ok"]}  # fmt: skip
    assert bad == {}, bad
    assert len(tf["displays"]) == 13
    frames = {d["frame"] for d in tf["displays"].values()}
    assert {"map", "odom", "base_link"} <= frames  # the map's frame needs map -> odom
    model = tf["robot_model"]
    assert model["description_is_the_urdf"] and model["links_without_tf"] == [], model
