"""Fixtures for ROS-level tests: a real roscore on a free loopback port per test session, and
the real nodes started as processes. Only processes started here are stopped, by their PID."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from adaptive_guide.bringup.supervisor import (
    free_port,
    ros_env,
    stop_process_group,
    wait_for_master,
)

ROOT = Path(__file__).resolve().parents[2]
VENV_BIN = Path(sys.executable).parent


class RosGraph:
    """A roscore of this test session and the nodes a test starts in it."""

    def __init__(self, port: int, log_dir: Path):
        self.port = port
        self.log_dir = log_dir
        self.env = ros_env(port, log_dir)
        self.procs: list[subprocess.Popen] = []
        self.core: subprocess.Popen | None = None

    def start_core(self) -> None:
        log = open(self.log_dir / "roscore.log", "w")
        self.core = subprocess.Popen(
            ["roscore", "-p", str(self.port)],
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        # the master answers before rosout and /run_id are ready: wait for both
        wait_for_master(self.env["ROS_MASTER_URI"], 30.0)

    def start_node(self, name: str, *args: str, log_name: str | None = None) -> subprocess.Popen:
        """Start nodes/<name> with ROS remapping/param args (e.g. "_rate_hz:=10")."""
        log = open(self.log_dir / f"{log_name or name}.log", "w")
        proc = subprocess.Popen(
            [str(VENV_BIN / "python"), str(ROOT / "nodes" / name), *args],
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        self.procs.append(proc)
        return proc

    def stop(self, proc: subprocess.Popen) -> None:
        stop_process_group(proc, timeout_s=5.0)

    def shutdown(self) -> None:
        for p in reversed(self.procs):
            stop_process_group(p, timeout_s=5.0)
        if self.core is not None:
            stop_process_group(self.core, timeout_s=10.0)


@pytest.fixture(scope="session")
def ros_graph(tmp_path_factory):
    """A roscore on a free port for the whole session; this process becomes a client of it."""
    graph = RosGraph(free_port(), tmp_path_factory.mktemp("ros"))
    graph.start_core()
    os.environ.update(
        {k: graph.env[k] for k in ("ROS_MASTER_URI", "ROS_IP", "ROS_HOSTNAME", "ROS_LOG_DIR")}
    )
    yield graph
    graph.shutdown()


@pytest.fixture(scope="session")
def ros_client(ros_graph):
    """Init this test process as a rospy node (once per session, as rospy allows)."""
    import rospy

    rospy.init_node("pytest_client", anonymous=True, disable_signals=True)
    yield rospy
    rospy.signal_shutdown("tests done")


@pytest.fixture
def node_procs(ros_graph):
    """Nodes started in a test are stopped at its end."""
    started: list[subprocess.Popen] = []
    names: set[str] = set()

    def start(name: str, *args: str, log_name: str | None = None) -> subprocess.Popen:
        p = ros_graph.start_node(name, *args, log_name=log_name)
        started.append(p)
        names.add(name)
        return p

    yield start
    for p in reversed(started):
        stop_process_group(p, timeout_s=5.0)
    # a node's private parameters outlive it on the parameter server: clear them so that the
    # next test's node of the same name starts from its own arguments
    import rosgraph

    master = rosgraph.Master("/conftest", master_uri=ros_graph.env["ROS_MASTER_URI"])
    for name in names:
        try:
            if master.hasParam(f"/{name}"):
                master.deleteParam(f"/{name}")
        except Exception:  # the master is gone at session end: nothing to clear
            pass
