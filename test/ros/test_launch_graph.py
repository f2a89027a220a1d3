"""launch/guide.launch (issue 15): the same graph and walk as scripts/bringup, started by
scripts/launch with only scenario, subject, condition (and the sim's pace) on a roscore of its
own (scripts/bringup's environment: loopback, the checkout as ROS package).

One graph for the module (about 60 s): scripts/launch plans the walk as the bringup does
(bringup/launch_plan.py: the map, the run folder), so the parameters on its master equal what
scripts/bringup sets for the same run (its plan, the node list derived from it; the launch adds
only nodes/goal_sender's), tf holds every arm link (robot_state_publisher) where the emulator
measures the handle and map -> base_link (nodes/map_odom), every node reports on /diagnostics
at 1 Hz, no process of the graph listens on a non-loopback address, and nodes/goal_sender's
goal is reached: the planner's SUCCEEDED with the true base in the goal region, and the speech
node's record says the start, the two turns and the arrival in that order.
"""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from launch_probe import assert_one_parent_per_tf_frame  # beside this file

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
from adaptive_guide.evaluation.judge import load_goal_region

pytestmark = pytest.mark.ros

ROOT = Path(__file__).resolve().parents[2]
# the master's own keys (roscore and roslaunch set them in both graphs)
MASTER_KEYS = {"run_id", "rosdistro", "rosversion", "roslaunch"}
# the launch graph's own node (the bringup's monitor sends the goal itself)
LAUNCH_ONLY = "goal_sender"
# the run: the corridor with two turns, subject 1, adaptive; the sim as fast as it goes
CFG = BringupParams(real_time_factor=0.0)
GOAL_XY_M = (14.0, 6.0)  # config/scenarios/corridor_two_turns.yaml
WALK_S = 240.0  # wall guard for the walk [s]


@contextlib.contextmanager
def launched(tmp: Path):
    """roscore and `scripts/launch guide.launch` (the bringup's parameters) on a free port,
    until every node has registered; the graph's handles; everything stopped at the end."""
    cfg = CFG
    bringup = Bringup(cfg, monitor_factory=lambda **_k: None, out_dir=tmp / "run")
    run_dir = bringup.folder.root
    specs, _ = plan_nodes(cfg, bringup.scenario_file, bringup.scenario, run_dir)
    expected = bringup._write_params(specs)  # what the bringup sets on its master
    port = free_port()
    env = ros_env(port, tmp / "ros")
    sup = Supervisor(env, tmp / "logs", stop_timeout_s=5.0)
    args = [f"scenario:={cfg.scenario}", f"subject:={cfg.subject_id}",
            f"condition:={cfg.condition}", f"real_time_factor:={cfg.real_time_factor}",
            f"output_dir:={run_dir}"]  # fmt: skip
    try:
        start_roscore(sup, port, 60.0)
        sup.start("roslaunch", [str(ROOT / "scripts" / "launch"), "guide.launch", *args])
        names = [s.name for s in specs]
        uri = env["ROS_MASTER_URI"]
        deadline = 90.0
        t0 = time.monotonic()
        while not nodes_registered(uri, [*names, LAUNCH_ONLY]):
            assert not sup.dead(), (tmp / "logs" / "roslaunch.log").read_text()[-3000:]
            assert time.monotonic() - t0 < deadline, f"nodes {names} not registered"
            time.sleep(0.2)
        yield {"sup": sup, "env": env, "expected": expected, "names": names, "tmp": tmp,
               "run_dir": run_dir}  # fmt: skip
    finally:
        sup.stop_all()


@pytest.fixture(scope="module")
def launch_graph(tmp_path_factory):
    with launched(tmp_path_factory.mktemp("launch")) as graph:
        yield graph


def test_launch_sets_the_bringups_parameters(launch_graph):
    import rosgraph

    master = rosgraph.Master("/test_launch", master_uri=launch_graph["env"]["ROS_MASTER_URI"])
    got = master.getParam("/")
    expected = launch_graph["expected"]
    # the launch's goal_sender: the scenario's file, as the bringup's emulator gets it
    sender = got.pop(LAUNCH_ONLY)
    assert sender["scenario"] == expected["/emulator"]["scenario"]
    assert sender["targets_file"] == "" and sender["destination"] == ""
    assert "/obstacle_avoidance/costmap" in sender["wait_for_topics"]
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
        [sys.executable, str(Path(__file__).with_name("launch_probe.py")), "--diag-s", "4.0",
         "--walk-s", str(WALK_S)],
        env=launch_graph["env"], capture_output=True, text=True, timeout=WALK_S + 180,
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


def test_every_tf_frame_has_one_parent(probe):
    assert_one_parent_per_tf_frame(probe["tf_parents"])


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


def test_tf_holds_map_to_base_link(probe):
    mb = probe["map_base"]
    # map -> odom is config/map_odom.yaml's identity (the emulator's odom is the map frame)
    assert mb["map_odom_xyz_m"] == [0.0, 0.0, 0.0] and mb["map_odom_qzw"] == [0.0, 1.0]
    # so map -> base_link at an /odom stamp is that /odom pose
    # (to 1 mm, 1e-3 in the quaternion: tf interpolates between the emulator's samples)
    assert math.dist(mb["tf_xy_m"], mb["odom_xy_m"]) < 1e-3
    assert mb["tf_qzw"] == pytest.approx(mb["odom_qzw"], abs=1e-3)


def test_the_launch_graph_walks_to_the_scenarios_goal(launch_graph, probe):
    walk = probe["walk"]
    codes = [c for c, _t in walk["status"]]
    assert codes and codes[-1] == 3, walk  # SUCCEEDED
    # ACTIVE before the first SUCCEEDED: goal_sender's goal was taken, then walked to
    assert 1 in codes[: codes.index(3)], walk
    # the true base is where the planner says it arrived
    d = math.dist(walk["true_base_xy_m"], GOAL_XY_M)
    assert d < load_goal_region("bringup").radius_base_m, walk
    # the speech node's record in the run folder: the walk as the person heard it
    lines = (launch_graph["run_dir"] / "speech.jsonl").read_text().splitlines()
    texts = [json.loads(ln)["text"] for ln in lines if ln]
    start = [i for i, t in enumerate(texts) if t.startswith("starting, ")]
    turns = [i for i, t in enumerate(texts) if t.startswith("turn ")]
    arrived = [i for i, t in enumerate(texts) if t == "you have arrived"]
    assert start and arrived and len(turns) >= 2, texts
    assert start[0] < turns[0] and turns[-1] < arrived[0], texts
    assert [texts[i].split()[1] for i in turns[:2]] == ["left", "right"], texts


def graph_processes(ros_dir: str) -> list[int]:
    """PIDs of the processes whose command line names ``ros_dir`` (every node roslaunch starts
    gets ``__log:=<ros_dir>/...``), roscore's own but."""
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) == os.getpid():
            continue
        try:
            cmdline = (proc / "cmdline").read_bytes().decode(errors="replace")
        except OSError:  # gone meanwhile
            continue
        # the master's own (rosmaster, rosout) are roscore's, which the fixture stops last
        if ros_dir in cmdline and "rosmaster" not in cmdline and "__name:=rosout" not in cmdline:
            pids.append(int(proc.name))
    return pids


def assert_stopping_leaves_no_node(graph: dict) -> None:
    """roslaunch stopped as the bringup stops a process (SIGINT to its group, SIGKILL after
    5 s) leaves none of its nodes running within 20 s (the stragglers are killed either way)."""
    graph["sup"].stop(["roslaunch"])
    ros_dir = str(graph["tmp"] / "ros")
    deadline = time.monotonic() + 20.0
    while (left := graph_processes(ros_dir)) and time.monotonic() < deadline:
        time.sleep(0.2)
    names = {}
    for pid in left:
        with contextlib.suppress(OSError):
            names[pid] = Path(f"/proc/{pid}/cmdline").read_bytes().split(b"\0")[:3]
    for pid in left:  # never leave them running, whatever the verdict
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    assert not left, names


def test_stopping_the_launch_as_it_starts_leaves_no_node_running(tmp_path):
    """Stopped as soon as every node has registered (most still subscribing, or waiting for
    the first goal): before, a node (goal_sender, obstacle_avoidance or the emulator) was left
    running in 6 of 9 such stops, rospy's SIGINT shutdown waiting for a lock its interrupted
    main thread held (adaptive_guide/stop_request.py); it is a race, so a pass alone proves
    little, a failure a lot."""
    with launched(tmp_path) as graph:
        assert_stopping_leaves_no_node(graph)


def test_stopping_the_launch_after_the_walk_leaves_no_node_running(launch_graph):
    """Last of the module: the graph that walked. Before, the emulator, which publishes from
    its main thread, could hang in rospy's SIGINT shutdown inside a publish and outlive the
    test (13 min once)."""
    assert_stopping_leaves_no_node(launch_graph)
