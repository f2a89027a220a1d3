"""launch/guide.launch (issue 15): the same graph as scripts/bringup, started by roslaunch on a
roscore of its own (scripts/bringup's environment: loopback, the checkout as ROS package).

One graph for the module (about 30 s): the parameters on its master equal what scripts/bringup
sets for the same run (bringup/planning.py's plan, the node list derived from it), tf holds
every arm link (robot_state_publisher) where the emulator measures the handle, every node
reports on /diagnostics at 1 Hz, and no process of the graph listens on a non-loopback address.
"""

from __future__ import annotations

import itertools
import json
import math
import subprocess
import sys
import time
from pathlib import Path

import pytest

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.planning import plan_nodes
from adaptive_guide.bringup.running import Bringup
from adaptive_guide.bringup.sockets import graph_listeners, non_loopback
from adaptive_guide.bringup.supervisor import (
    Supervisor,
    free_port,
    nodes_registered,
    ros_env,
    start_roscore,
)

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
# the master's own keys (roscore and roslaunch set them in both graphs)
MASTER_KEYS = {"run_id", "rosdistro", "rosversion", "roslaunch"}


def launch_args(cfg: BringupParams, specs) -> list[str]:
    """guide.launch's args for the run ``cfg`` as the bringup plans it."""
    p = {s.name: s.params for s in specs}
    return [
        f"scenario:={cfg.scenario}",
        f"subject:={cfg.subject_id}",
        f"seed:={cfg.seed}",
        f"condition:={cfg.condition}",
        f"planner:={cfg.planner}",
        f"targets_file:={p['human_guidance']['targets_file']}",
        f"map_file:={p.get('map_publisher', {}).get('map_file', '')}",
        f"human_pose_source:={cfg.human_pose_source}",
        f"safety_supervisor:={str(cfg.safety_supervisor).lower()}",
        f"real_time_factor:={cfg.real_time_factor}",
        f"output_dir:={p['speech']['output_dir']}",
    ]


@pytest.fixture(scope="module")
def launch_graph(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("launch")
    cfg = BringupParams()  # the default run: the planner node, the tracker, the corridor map
    bringup = Bringup(cfg, monitor_factory=lambda **_k: None, out_dir=tmp / "bringup")
    specs, _ = plan_nodes(cfg, bringup.scenario_file, bringup.scenario, bringup.folder.root)
    expected = bringup._write_params(specs)  # what the bringup sets on its master
    port = free_port()
    env = ros_env(port, tmp / "ros")
    sup = Supervisor(env, tmp / "logs", stop_timeout_s=5.0)
    try:
        start_roscore(sup, port, 60.0)
        sup.start("roslaunch", ["roslaunch", str(ROOT / "launch" / "guide.launch"),
                                *launch_args(cfg, specs)])  # fmt: skip
        names = [s.name for s in specs]
        uri = env["ROS_MASTER_URI"]
        deadline = 90.0
        t0 = time.monotonic()
        while not nodes_registered(uri, names):
            assert not sup.dead(), (tmp / "logs" / "roslaunch.log").read_text()[-3000:]
            assert time.monotonic() - t0 < deadline, f"nodes {names} not registered"
            time.sleep(0.2)
        yield {"sup": sup, "env": env, "expected": expected, "names": names, "tmp": tmp}
    finally:
        sup.stop_all()


def test_launch_sets_the_bringups_parameters(launch_graph):
    import rosgraph

    master = rosgraph.Master("/test_launch", master_uri=launch_graph["env"]["ROS_MASTER_URI"])
    got = master.getParam("/")
    expected = launch_graph["expected"]
    assert set(got) - MASTER_KEYS == {k.lstrip("/") for k in expected}
    for key, value in expected.items():
        assert got[key.lstrip("/")] == value, key
    # the node list of the bringup's plan, on the launch's master
    state = master.getSystemState()
    registered = {n for _t, ns in state[0] + state[1] for n in ns}
    assert {f"/{n}" for n in launch_graph["names"]} <= registered


@pytest.fixture(scope="module")
def probe(launch_graph):
    """tf and /diagnostics as a client of the launch graph's master sees them."""
    r = subprocess.run(
        [sys.executable, str(Path(__file__).with_name("launch_probe.py")), "--diag-s", "4.0"],
        env=launch_graph["env"], capture_output=True, text=True, timeout=180,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr[-3000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_tf_holds_every_arm_link_where_the_emulator_measures_the_handle(probe):
    tf = probe["tf"]
    expected = [f"arm_link{i}" for i in range(9)] + ["ee_link", "front_laser", "rear_laser"]
    assert tf["links_in_base"] == expected
    # robot_state_publisher's chain from /joint_states = the emulator's FK of the handle
    err = math.dist(tf["tf_ee_m"], tf["measured_ee_m"])
    assert err < 0.01, (tf["tf_ee_m"], tf["measured_ee_m"])
    assert 0.5 < math.hypot(*tf["tf_ee_m"][:2]) < 1.2  # the handle is ~0.6-0.8 m from arm_link0


def test_no_process_of_the_graph_listens_beyond_loopback(launch_graph):
    sup = launch_graph["sup"]
    listeners = graph_listeners(m.pid for m in sup.procs.values())
    commands = " ".join(s.command for s in listeners)
    # the sockets were really seen: the master, rosout (C++), robot_state_publisher (C++),
    # roslaunch and every node of ours each listen (XML-RPC + TCPROS)
    for name in ["rosmaster", "rosout", "robot_state_publisher", "roslaunch"]:
        assert name in commands, name
    for name in launch_graph["names"]:
        assert sum(name in s.command for s in listeners) >= 2, name
    assert non_loopback(listeners) == [], non_loopback(listeners)


# nodes of the graph that are not ours (no "<node>: health" status): Debian's C++ node
NOT_OURS = {"robot_state_publisher"}


def test_every_node_reports_its_health_on_diagnostics_at_1_hz(launch_graph, probe):
    diags = probe["diagnostics"]
    ours = [n for n in launch_graph["names"] if n not in NOT_OURS]
    missing = [n for n in ours if f"{n}: health" not in diags]
    assert missing == [], sorted(diags)
    for n in ours:
        d = diags[f"{n}: health"]
        times = d["times"]
        assert len(times) >= 3, (n, times)
        periods = sorted(b - a for a, b in itertools.pairwise(times))
        assert abs(periods[len(periods) // 2] - 1.0) < 0.25, (n, periods)  # sim seconds
        assert d["hardware_id"] == n and "stale_inputs" in d["values"]
    # the scans are 25 Hz in sim time; the tracker counts them (rates are per sim second)
    tracker = diags["legs_tracker: health"]["values"]
    assert 15.0 < float(tracker["/scan_front rate_hz"]) < 30.0, tracker
    assert 15.0 < float(tracker["/scan_rear rate_hz"]) < 30.0, tracker
    # the emulator hears base_admittance's /cmd_vel, and no stream of it is stale
    emu = diags["emulator: health"]
    assert float(emu["values"]["/cmd_vel rate_hz"]) > 5.0, emu
    assert emu["values"]["stale_inputs"] == "", emu
