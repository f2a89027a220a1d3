"""Benchmark of the emulator: real-time factor of the physics alone (goal >= 20x), of the full
in-process emulator with scans, and of nodes/emulator publishing everything under a roscore
with real_time_factor 0 (goal >= 5x); and where the time per physics step goes. A world from a
map (willow_walk: the Willow SLAM map as merged boxes) beside a world of walls
(corridor_two_turns): build time, box count, scan time side by side, and the core's RTF there.

Prints JSON lines (INTERFACES.md). Usage: python bench/bench_emulator.py [--no-ros]
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pybullet as p
import yaml

from adaptive_guide.bringup.supervisor import free_port, ros_env, wait_for_master
from adaptive_guide.emulator import Emulator, EmulatorParams, load_scenario
from adaptive_guide.emulator.map_world import occupied_mask
from adaptive_guide.emulator.world import World
from adaptive_guide.robot_description import PACKAGE_ROOT

BENCH = "emulator"


def emit(
    metric: str, value: float, unit: str, reference: str | None = None, ratio: float | None = None
) -> None:
    fig = {"bench": BENCH, "metric": metric, "value": round(value, 3), "unit": unit}
    if reference is not None and ratio is not None:
        fig.update(reference=reference, ratio=round(ratio, 3))
    print(json.dumps(fig))
    sys.stdout.flush()


def make(scans: bool, scenario: str = "corridor_two_turns", **lidar) -> tuple[int, Emulator]:
    cid = p.connect(p.DIRECT)
    params = EmulatorParams()
    if lidar:
        params = dataclasses.replace(params, lidar=dataclasses.replace(params.lidar, **lidar))
    emu = Emulator(cid, params, scenario, subject_id=3, seed=0)
    if not scans:
        for k in emu._next_scan:
            emu._next_scan[k] = math.inf
    return cid, emu


def run_rtf(
    scans: bool, sim_s: float = 6.0, scenario: str = "corridor_two_turns"
) -> tuple[float, float]:
    """(sim time / wall time, sim time / this process' CPU time): on a shared machine the
    second is what the emulator would reach with a core to itself."""
    cid, emu = make(scans, scenario)
    emu.step(0.2, cmd_vel=(0.4, 0.0, 0.0))
    t0, c0 = time.perf_counter(), time.process_time()
    t_sim0 = emu.time
    while emu.time - t_sim0 < sim_s:
        emu.step(0.02, cmd_vel=(0.4, 0.0, 0.05))
    sim = emu.time - t_sim0
    rtf = sim / (time.perf_counter() - t0), sim / (time.process_time() - c0)
    p.disconnect(cid)
    return rtf


def breakdown() -> None:
    """Mean cost [us] of each part of a physics step and of a scan."""
    cid, emu = make(False)
    emu.step(0.2, cmd_vel=(0.4, 0.0, 0.0))
    n = 3000
    q, dq = emu.robot.joint_states()
    c = emu.controller
    w = emu.walker

    def timed(f, reps=n) -> float:
        t0 = time.perf_counter()
        for _ in range(reps):
            f()
        return (time.perf_counter() - t0) / reps * 1e6

    total = timed(lambda: emu.step())
    parts = {
        "step_us_stepSimulation": timed(lambda: p.stepSimulation(physicsClientId=cid)),
        "step_us_getJointStates": timed(emu.robot.joint_states),
        "step_us_controller_update": timed(lambda: c.update(q, dq, 0.001)),
        "step_us_gravity_at": timed(lambda: c.gravity_at(q)),
        "step_us_setJointMotorControlArray": timed(lambda: emu.robot.apply_torques(emu._tau)),
        "step_us_walker": timed(lambda: w.step(0.001, w.hand_force((0, 0, 1), (0, 0, 0)))),
        "step_us_base_drive": timed(lambda: emu.base.step(emu.time, 0.001)),
    }
    emit("step_us_total", total, "us")
    for k, v in parts.items():
        emit(k, v, "us")
    emit("step_us_python_glue", total - sum(parts.values()), "us")
    emit("scan_us_per_scanner", timed(lambda: emu.get_scan("front", fresh=True), 200), "us")
    p.disconnect(cid)


def map_world(reps: int = 300) -> None:
    """willow_walk (the Willow map's occupied cells as merged boxes) against
    corridor_two_turns (8 walls, 3 boxes): World build time, box count, and the scan time
    [us per scanner], interleaved so that both see the same machine load; the Willow scan in
    one pass too (map_near_pass_m 0), and the core's RTF with both scanners on Willow."""
    scenario = load_scenario("willow_walk")  # the map is read here, not in the timed build
    cid = p.connect(p.DIRECT)
    t0 = time.perf_counter()
    world = World(cid, scenario)
    emit("willow_world_build_ms", (time.perf_counter() - t0) * 1e3, "ms")
    emit("willow_map_boxes", world.map_box_count, "boxes")
    emit("willow_map_occupied_cells", int(occupied_mask(scenario.grid).sum()), "cells")
    p.disconnect(cid)
    worlds = {
        "corridor": make(True),
        "willow": make(True, "willow_walk"),
        "willow_one_pass": make(True, "willow_walk", map_near_pass_m=0.0),
    }
    for _, emu in worlds.values():
        emu.step(0.2, cmd_vel=(0.4, 0.0, 0.0))
    wall = dict.fromkeys(worlds, 0.0)
    cpu = dict.fromkeys(worlds, 0.0)  # this process' CPU time: steadier on a loaded machine
    for _ in range(reps):
        for name, (_, emu) in worlds.items():
            t0, c0 = time.perf_counter(), time.process_time()
            emu.get_scan("front", fresh=True)
            wall[name] += time.perf_counter() - t0
            cpu[name] += time.process_time() - c0
    for clock, spent in (("", wall), ("cpu_", cpu)):
        us = {k: v / reps * 1e6 for k, v in spent.items()}
        emit(f"scan_{clock}us_corridor_walls", us["corridor"], "us")
        emit(
            f"scan_{clock}us_willow_map",
            us["willow"],
            "us",
            "corridor_two_turns scan",
            us["willow"] / us["corridor"],
        )
        emit(
            f"scan_{clock}us_willow_map_one_pass",
            us["willow_one_pass"],
            "us",
            "willow two-pass scan",
            us["willow_one_pass"] / us["willow"],
        )
    for cid, _ in worlds.values():
        p.disconnect(cid)
    rtf_wall, rtf_cpu = run_rtf(True, scenario="willow_walk")
    emit("willow_core_with_scans_rtf", rtf_wall, "x")
    emit("willow_core_with_scans_rtf_per_cpu_time", rtf_cpu, "x")


def publish_costs() -> None:
    """Cost [ms per sim second] of building and serializing each topic's messages at its rate
    (the node's ROS publishing path without the sockets)."""
    from io import BytesIO

    from adaptive_guide.ros import emulator_io as io

    cid, emu = make(True)
    emu.step(0.2, cmd_vel=(0.4, 0.0, 0.0))
    r, lid = emu.params.rates, emu.params.lidar
    scan = emu.get_scan("front")
    builders = {
        "clock": (r.clock_rate_hz, lambda: io.clock_msg(emu.time)),
        "scans": (2 * lid.rate_hz, lambda: io.scan_msg(scan)),
        "odom": (
            r.odom_rate_hz,
            lambda: io.odom_msg(emu.time, emu.base_pose(), emu.base_velocity()),
        ),
        "joint_states": (
            r.joint_states_rate_hz,
            lambda: io.joint_state_msg(emu.time, *emu.joint_states()),
        ),
        "ee_pose_wrench_tf": (
            3 * r.ee_rate_hz,
            lambda: io.pose_msg(emu.time, "arm_link0", *emu.ee_pose()),
        ),
        "ground_truth": (
            r.ground_truth_rate_hz,
            lambda: io.human_pose_msg(emu.time, emu.human_pose()),
        ),
    }
    total = 0.0
    for name, (rate, build) in builders.items():
        reps = 300
        t0 = time.perf_counter()
        for _ in range(reps):
            build().serialize(BytesIO())
        ms_per_sim_s = (time.perf_counter() - t0) / reps * rate * 1e3
        total += ms_per_sim_s
        emit(f"publish_ms_per_sim_s_{name}", ms_per_sim_s, "ms")
    emit("publish_ms_per_sim_s_total", total, "ms")
    p.disconnect(cid)


def _stop(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGINT)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()


def _cpu_s(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def node_rtf(wall_s: float = 8.0) -> tuple[float, float] | None:
    """nodes/emulator with real_time_factor 0 under its own roscore; this process subscribes
    to every topic it publishes (so each is serialized and sent)."""
    port = free_port()
    tmp = Path(tempfile.mkdtemp(prefix="bench_emulator_"))
    env = ros_env(port, tmp)
    cfg = yaml.safe_load((PACKAGE_ROOT / "config" / "emulator.yaml").read_text())
    cfg.update(real_time_factor=0.0, scenario="config/scenarios/corridor_two_turns.yaml")
    (tmp / "emulator.yaml").write_text(yaml.safe_dump(cfg))
    core = subprocess.Popen(
        ["roscore", "-p", str(port)],
        env=env,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
        start_new_session=True,
    )
    node = None
    try:
        os.environ.update({k: env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME")})
        import rospy
        from geometry_msgs.msg import PoseStamped, WrenchStamped
        from nav_msgs.msg import Odometry
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState, LaserScan
        from tf2_msgs.msg import TFMessage

        try:
            wait_for_master(env["ROS_MASTER_URI"], 30.0)
        except RuntimeError:
            return None
        rospy.init_node("bench_emulator", anonymous=True, disable_signals=True)
        clock = []
        rospy.Subscriber(
            "/clock", Clock, lambda m: clock.append((time.monotonic(), m.clock.to_sec()))
        )
        for topic, ty in (
            ("/scan_front", LaserScan),
            ("/scan_rear", LaserScan),
            ("/odom", Odometry),
            ("/tf", TFMessage),
            ("/joint_states", JointState),
            ("/cartesian_impedance_controller/ee_pose", PoseStamped),
            ("/cartesian_impedance_controller/ee_wrench", WrenchStamped),
            ("/ground_truth/human_pose", PoseStamped),
        ):
            rospy.Subscriber(topic, ty, lambda m: None, queue_size=10)
        node = subprocess.Popen(
            [
                sys.executable,
                str(PACKAGE_ROOT / "nodes" / "emulator"),
                f"_config_file:={tmp / 'emulator.yaml'}",
            ],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            start_new_session=True,
        )
        deadline = time.monotonic() + 30
        while not clock and time.monotonic() < deadline:
            time.sleep(0.1)
        time.sleep(2.0)  # connections settle
        n0 = len(clock)
        cpu0 = _cpu_s(node.pid)
        time.sleep(wall_s)
        cpu1 = _cpu_s(node.pid)
        (w0, s0), (w1, s1) = clock[n0], clock[-1]
        rospy.signal_shutdown("bench done")
        return (s1 - s0) / (w1 - w0), (s1 - s0) / (cpu1 - cpu0)
    finally:
        if node is not None:
            _stop(node)
        _stop(core)


def main() -> None:
    emit("load_average_1min", os.getloadavg()[0], "processes")
    for name, scans in (("physics", False), ("core_with_scans", True)):
        wall, cpu = run_rtf(scans)
        emit(f"{name}_rtf", wall, "x")
        emit(f"{name}_rtf_per_cpu_time", cpu, "x")
    breakdown()
    map_world()
    publish_costs()
    if "--no-ros" not in sys.argv:
        r = node_rtf()
        if r is not None:
            emit("node_rtf", r[0], "x")
            emit("node_rtf_per_cpu_time", r[1], "x")


if __name__ == "__main__":
    main()
