"""Process supervisor of the bringup: roscore on a free loopback port, the nodes, rosbag.

Every child is started in its own session (process group), so that stopping it reaches its
children too (roscore's rosmaster and rosout, rosbag's recorder). Only processes started here
are ever signalled, by process group id, never by name. On Linux each child also gets
PR_SET_PDEATHSIG = SIGKILL, so a SIGKILLed bringup does not leave its direct children behind.
ROS-free (rosgraph, the master's XML-RPC client, is used to wait for the master and set params).
"""

from __future__ import annotations

import ctypes
import json
import os
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

from adaptive_guide.robot_description import PACKAGE_ROOT

DEFAULT_ROS_PORT = 11311  # never used: a bringup must not meet somebody else's roscore
PR_SET_PDEATHSIG = 1


def stop_process_group(proc: subprocess.Popen, timeout_s: float = 10.0) -> None:
    """SIGINT to the process group of ``proc`` (started with ``start_new_session=True``: a node,
    or roscore and its children), then SIGKILL after ``timeout_s`` [s]; a process that has
    ended already is left alone. For the tests' and the benchmarks' own children."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGINT)
        proc.wait(timeout=timeout_s)
    except (subprocess.TimeoutExpired, ProcessLookupError):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait()


def free_port(host: str = "127.0.0.1") -> int:
    """A free TCP port on ``host`` (asked from the kernel), never 11311."""
    while True:
        with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
            s.bind((host, 0))
            port = s.getsockname()[1]
        if port != DEFAULT_ROS_PORT:
            return port


#: LD_PRELOAD shim built by scripts/setup (cpp_controller/src/loopback_bind.cpp): a wildcard
#: bind() binds loopback, or the address in :data:`BIND_IP_ENV`. roscpp's XML-RPC server (rosout,
#: robot_state_publisher, rviz) binds 0.0.0.0 whatever ROS_IP says, rospy binds 0.0.0.0 for any
#: ROS_IP but loopback: without the shim a graph on --ros-ip would listen on every interface.
LOOPBACK_SHIM = PACKAGE_ROOT / "build" / "cpp" / "libadaptive_guide_loopback_bind.so"
BIND_IP_ENV = "ADAPTIVE_GUIDE_BIND_IP"
LOOPBACK_IP = "127.0.0.1"


def ros_env(
    port: int,
    ros_log_dir: Path,
    base: Mapping[str, str] | None = None,
    ros_ip: str | None = None,
) -> dict[str, str]:
    """Environment of every child: master on ``port``, logs under ``ros_log_dir``, the venv's
    python first on PATH, the checkout as ROS package path. Without ``ros_ip`` every socket of
    the graph listens on loopback only (ROS_IP/ROS_HOSTNAME 127.0.0.1 and the bind shim
    :data:`LOOPBACK_SHIM` preloaded); with it the graph advertises and listens on that IPv4
    address alone (a network interface, for a second machine), master included: the shim
    turns wildcard binds into that address (:data:`BIND_IP_ENV`)."""
    env = dict(os.environ if base is None else base)
    venv_bin = str(Path(sys.executable).parent)
    host = ros_ip or LOOPBACK_IP
    env.update(
        ROS_MASTER_URI=f"http://{host}:{port}",
        ROS_IP=host,
        ROS_HOSTNAME=host,
        ROS_PACKAGE_PATH=str(PACKAGE_ROOT),
        ROS_LOG_DIR=str(ros_log_dir),
        ROS_HOME=str(ros_log_dir),
        PATH=f"{venv_bin}:{env.get('PATH', '')}",
        PYTHONUNBUFFERED="1",
    )
    preload = [p for p in env.get("LD_PRELOAD", "").split(":") if p and p != str(LOOPBACK_SHIM)]
    env.pop(BIND_IP_ENV, None)
    if LOOPBACK_SHIM.exists():
        preload.insert(0, str(LOOPBACK_SHIM))
        if ros_ip is not None:
            env[BIND_IP_ENV] = ros_ip
    if preload:
        env["LD_PRELOAD"] = ":".join(preload)
    else:
        env.pop("LD_PRELOAD", None)
    return env


def _child_setup() -> None:  # pragma: no cover - runs in the child between fork and exec
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
        # SIGINT back to its default: a shell without job control starts background commands
        # with SIGINT ignored, which the children would inherit and then only stop by SIGKILL
        libc.signal(signal.SIGINT, 0)  # 0 = SIG_DFL (libc's call: safe in any thread)
    except OSError:
        pass


def proc_stats() -> Iterator[tuple[int, list[str]]]:
    """(pid, the fields of /proc/<pid>/stat after the command name: state, ppid, pgrp, ...) of
    every live (not zombie) process; one that ends while it is read is skipped."""
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open(f"/proc/{entry}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields and fields[0] != "Z":
            yield int(entry), fields


def group_members(pgid: int) -> list[int]:
    """Live (not zombie) processes of the process group ``pgid``, from /proc."""
    out = [pid for pid, fields in proc_stats() if int(fields[2]) == pgid]
    return out


def group_alive(pgid: int) -> bool:
    """True while any live process of the process group ``pgid`` exists (a zombie waiting for
    init to reap it does not count: it runs nothing and holds no memory)."""
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return bool(group_members(pgid)) if os.path.isdir("/proc") else True


@dataclass
class Managed:
    """One started process (the leader of its own process group)."""

    name: str
    proc: subprocess.Popen
    log_path: Path
    log: IO[str]
    started_wall_s: float
    stopping: bool = False
    exit_code: int | None = None

    @property
    def pid(self) -> int:
        return self.proc.pid

    def poll(self) -> int | None:
        rc = self.proc.poll()
        if rc is not None:
            self.exit_code = rc
        return rc


@dataclass
class Supervisor:
    """Starts processes, reports the ones that died, stops them all (and only them)."""

    env: dict[str, str]
    log_dir: Path
    stop_timeout_s: float = 5.0
    pids_path: Path | None = None  # rewritten at every start (a record even if startup fails)
    procs: dict[str, Managed] = field(default_factory=dict)

    def start(
        self, name: str, argv: Sequence[str], env: Mapping[str, str] | None = None
    ) -> Managed:
        """Start ``argv`` as ``name`` (log: ``log_dir/<name>.log``, stdout and stderr)."""
        if name in self.procs and self.procs[name].poll() is None:
            raise RuntimeError(f"{name} is already running (pid {self.procs[name].pid})")
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log_path = self.log_dir / f"{name}.log"
        log = open(log_path, "w")  # closed in stop()
        proc = subprocess.Popen(
            list(argv),
            env=dict(self.env if env is None else env),
            stdin=subprocess.DEVNULL,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
            preexec_fn=_child_setup if sys.platform.startswith("linux") else None,
            cwd=str(PACKAGE_ROOT),
        )
        m = Managed(name, proc, log_path, log, time.monotonic())
        self.procs[name] = m
        if self.pids_path is not None:
            self.write_pids(self.pids_path)
        return m

    def start_node(self, name: str, *ros_args: str) -> Managed:
        """nodes/<name> with the venv's python and ROS args (``_param:=v``, remaps)."""
        script = PACKAGE_ROOT / "nodes" / name
        if not script.exists():
            raise FileNotFoundError(f"no node {script}")
        return self.start(name, [sys.executable, str(script), *ros_args])

    def dead(self) -> list[Managed]:
        """Processes that exited without being asked to."""
        return [m for m in self.procs.values() if not m.stopping and m.poll() is not None]

    def pids(self) -> dict[str, int]:
        return {n: m.pid for n, m in self.procs.items()}

    def write_pids(self, path: Path) -> None:
        path.write_text(json.dumps(self.pids(), indent=1) + "\n")

    def kill(self, name: str, sig: int = signal.SIGKILL) -> None:
        """Send ``sig`` to the process group of ``name`` (fault injection and tests)."""
        m = self.procs[name]
        if m.poll() is None:
            os.killpg(m.pid, sig)

    def stop(self, names: Sequence[str] | None = None) -> dict[str, int | None]:
        """Stop ``names`` (default: all) together: SIGINT to each group, then SIGKILL to the
        groups that are still alive after ``stop_timeout_s``. Returns the exit codes."""
        todo = [self.procs[n] for n in (names if names is not None else list(self.procs))]
        for m in todo:
            m.stopping = True
            if m.poll() is None:
                try:
                    os.killpg(m.pid, signal.SIGINT)
                except ProcessLookupError:
                    pass
        deadline = time.monotonic() + self.stop_timeout_s
        for m in todo:
            try:
                m.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
            # the whole group gets the grace, not only its leader: `rosbag record` (Python)
            # exits at once on SIGINT while its C++ recorder is still closing the bag, and a
            # SIGKILL then left run.bag.active behind (a CI run of the Ctrl-C test)
            while group_alive(m.pid) and time.monotonic() < deadline:
                time.sleep(0.02)
        for m in todo:
            # the leader may be gone while members of its group (e.g. rosmaster) are not
            if m.poll() is None or group_alive(m.pid):
                try:
                    os.killpg(m.pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            m.proc.wait()
            m.poll()
            deadline = time.monotonic() + 2.0  # SIGKILL is asynchronous for the members
            while group_alive(m.pid) and time.monotonic() < deadline:
                time.sleep(0.02)
            if not m.log.closed:
                m.log.close()
        return {m.name: m.exit_code for m in todo}

    def stop_all(self, last: Sequence[str] = ("roscore",)) -> dict[str, int | None]:
        """Everything but ``last`` together, then ``last`` (the master goes last)."""
        first = [n for n in self.procs if n not in last]
        codes = self.stop(first)
        codes.update(self.stop([n for n in last if n in self.procs]))
        return codes

    def all_stopped(self) -> bool:
        return all(m.poll() is not None and not group_alive(m.pid) for m in self.procs.values())


def wait_for_master(master_uri: str, timeout_s: float, proc: Managed | None = None) -> None:
    """Block until the master answers and roscore has set /run_id (rosout is then up)."""
    import rosgraph

    master = rosgraph.Master("/bringup_wait", master_uri=master_uri)
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        if proc is not None and proc.poll() is not None:
            raise RuntimeError(f"roscore exited with {proc.exit_code} (see {proc.log_path})")
        try:
            master.getParam("/run_id")
            return
        except Exception:  # connection refused / not yet set: both mean "not ready"
            time.sleep(0.2)
    raise RuntimeError(f"no ROS master at {master_uri} after {timeout_s:.0f} s")


def set_params(master_uri: str, values: Mapping[str, Any]) -> None:
    """Set each ``{name: value}`` on the master (a dict value fills a namespace)."""
    import rosgraph

    master = rosgraph.Master("/bringup", master_uri=master_uri)
    for name, value in values.items():
        master.setParam(name, value)


def nodes_registered(
    master_uri: str, publishers: Sequence[str], subscribers: Sequence[str] = ()
) -> bool:
    """Do the nodes ``publishers`` (names without the leading /) each publish something and
    ``subscribers`` each subscribe to something on the master? False while it does not answer."""
    import rosgraph

    master = rosgraph.Master("/bringup", master_uri=master_uri)
    try:
        pubs, subs, _srvs = master.getSystemState()
    except Exception:  # connection refused / master busy: not registered yet
        return False
    pub_nodes = {n for _t, ns in pubs for n in ns}
    sub_nodes = {n for _t, ns in subs for n in ns}
    return all(f"/{n}" in pub_nodes for n in publishers) and all(
        f"/{n}" in sub_nodes for n in subscribers
    )


def start_roscore(sup: Supervisor, port: int, timeout_s: float) -> Managed:
    """``roscore -p port`` under ``sup``; returns once the master is ready."""
    core = sup.start("roscore", ["roscore", "-p", str(port)])
    wait_for_master(sup.env.get("ROS_MASTER_URI", f"http://127.0.0.1:{port}"), timeout_s, core)
    return core


def install_signal_handlers() -> None:
    """SIGTERM and SIGHUP raise KeyboardInterrupt in the main thread, as Ctrl-C does, so the
    bringup's ``finally`` stops every child. SIGINT raises it too even when the bringup was
    started with SIGINT ignored (a background command of a shell without job control: Python
    then leaves it ignored and `kill -INT` would not stop the run)."""

    def handler(signum, _frame):
        raise KeyboardInterrupt(f"signal {signum}")

    for s in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(s, handler)
    signal.signal(signal.SIGINT, signal.default_int_handler)
