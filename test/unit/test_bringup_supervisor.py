"""The supervisor stops exactly what it started, children included, and nothing else."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

from adaptive_guide.bringup.resources import ResourceLog, sample_groups
from adaptive_guide.bringup.supervisor import (
    DEFAULT_ROS_PORT,
    Supervisor,
    free_port,
    group_alive,
    ros_env,
)

# a parent that starts a child and ignores SIGINT: only SIGKILL of the group stops both
STUBBORN = (
    "import signal, subprocess, sys, time\n"
    "signal.signal(signal.SIGINT, signal.SIG_IGN)\n"
    "subprocess.Popen([sys.executable, '-c', "
    "'import signal, time; signal.signal(signal.SIGINT, signal.SIG_IGN); time.sleep(60)'])\n"
    "time.sleep(60)\n"
)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # a zombie (exited, not reaped by a parent that is not us) counts as gone
    with open(f"/proc/{pid}/stat") as f:
        return f.read().split(")")[-1].split()[0] != "Z"


def _children(pgid: int) -> list[int]:
    out = []
    for e in os.listdir("/proc"):
        if e.isdigit():
            try:
                with open(f"/proc/{e}/stat") as f:
                    if int(f.read().rsplit(")", 1)[1].split()[2]) == pgid:
                        out.append(int(e))
            except (OSError, IndexError):
                pass
    return out


def test_children_stop_on_sigint_even_if_the_parent_ignores_it(tmp_path):
    # a shell without job control starts background commands with SIGINT ignored: the nodes
    # must still stop politely (KeyboardInterrupt) rather than by the SIGKILL after the grace
    sup = Supervisor(dict(os.environ), tmp_path, stop_timeout_s=10.0)
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        sup.start("child", [sys.executable, "-c", "import time; time.sleep(60)"])
    finally:
        signal.signal(signal.SIGINT, old)
    try:
        time.sleep(1.0)  # the child's python is up (its SIGINT handler installed)
        codes = sup.stop_all(last=())
        assert codes["child"] in (1, -signal.SIGINT)  # KeyboardInterrupt, not -SIGKILL
    finally:
        sup.stop_all(last=())


def test_free_port_and_env(tmp_path):
    port = free_port()
    assert port != DEFAULT_ROS_PORT and 1024 < port < 65536
    env = ros_env(port, tmp_path, base={"PATH": "/usr/bin"})
    assert env["ROS_MASTER_URI"] == f"http://127.0.0.1:{port}"
    assert env["ROS_IP"] == env["ROS_HOSTNAME"] == "127.0.0.1"
    assert env["ROS_LOG_DIR"] == str(tmp_path)
    assert env["PATH"].split(":")[0] == os.path.dirname(sys.executable)


def test_stop_reaches_children_and_leaves_others_alone(tmp_path):
    # a generous grace so that the polite process ends by SIGINT even on a loaded machine
    sup = Supervisor(dict(os.environ), tmp_path, stop_timeout_s=5.0)
    outsider = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(30)"])
    try:
        polite = sup.start("polite", [sys.executable, "-c", "import time; time.sleep(60)"])
        stubborn = sup.start("stubborn", [sys.executable, "-c", STUBBORN])
        deadline = time.monotonic() + 30.0
        while len(_children(stubborn.pid)) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        members = _children(stubborn.pid)
        assert len(members) == 2
        res = sample_groups({"stubborn": stubborn.pid, "polite": polite.pid})
        assert res["stubborn"]["procs"] == 2 and res["stubborn"]["rss_mb"] > 1.0
        codes = sup.stop_all(last=("polite",))
        assert codes["polite"] == -signal.SIGINT or codes["polite"] == 1  # KeyboardInterrupt
        assert codes["stubborn"] == -signal.SIGKILL
        assert not any(_alive(p) for p in members)
        assert not group_alive(stubborn.pid) and not group_alive(polite.pid)
        assert sup.all_stopped()
        assert outsider.poll() is None  # not ours: untouched
    finally:
        outsider.kill()
        outsider.wait()


def test_dead_reports_only_unexpected_exits(tmp_path):
    sup = Supervisor(dict(os.environ), tmp_path, stop_timeout_s=1.0)
    crash = sup.start("crash", [sys.executable, "-c", "import sys; print('boom'); sys.exit(3)"])
    ok = sup.start("ok", [sys.executable, "-c", "import time; time.sleep(30)"])
    crash.proc.wait(timeout=10)
    assert [m.name for m in sup.dead()] == ["crash"] and crash.exit_code == 3
    sup.kill("ok")
    ok.proc.wait(timeout=10)
    assert sorted(m.name for m in sup.dead()) == ["crash", "ok"]
    sup.stop_all()
    assert sup.dead() == [] or all(m.stopping for m in sup.procs.values())
    assert "boom" in (tmp_path / "crash.log").read_text()


def test_resource_log_summary_per_process(tmp_path):
    sup = Supervisor(dict(os.environ), tmp_path, stop_timeout_s=1.0)
    busy = sup.start("busy", [sys.executable, "-c", "while True: pass"])
    try:
        log = ResourceLog(period_s=0.1)
        log.maybe_sample({"busy": busy.pid}, 0.0, force=True)
        # wait for some CPU time whatever the machine's load (no timing assertion)
        deadline = time.monotonic() + 30.0
        while time.monotonic() < deadline:
            if sample_groups({"busy": busy.pid})["busy"]["cpu_s"] >= 0.2:
                break
            time.sleep(0.05)
        log.maybe_sample({"busy": busy.pid}, 1.0, force=True)
        s = log.summary()
        a, b = log.samples
        cpu = b["procs"]["busy"]["cpu_s"] - a["procs"]["busy"]["cpu_s"]
        assert cpu > 0.0 and s["samples"] == 2 and s["sim_s"] == 1.0
        assert s["procs"]["busy"]["cpu_pct"] == 100.0 * cpu / (b["wall_s"] - a["wall_s"])
        assert s["procs"]["busy"]["rss_end_mb"] > 1.0
        assert "bringup" in s["procs"]  # this process itself is sampled too
    finally:
        sup.stop_all()


def test_stop_process_group_stops_a_child_and_its_children():
    import subprocess
    import sys

    from adaptive_guide.bringup.supervisor import stop_process_group

    # a shell whose child sleeps: SIGINT to the group ends both
    proc = subprocess.Popen(
        ["/bin/sh", "-c", f"{sys.executable} -c 'import time; time.sleep(60)' & wait"],
        start_new_session=True,
    )
    stop_process_group(proc, timeout_s=5.0)
    assert proc.poll() is not None
    stop_process_group(proc)  # already ended: nothing happens


def test_ros_env_preloads_the_bind_shim_with_the_asked_address(tmp_path, monkeypatch):
    from adaptive_guide.bringup import supervisor

    shim = tmp_path / "libshim.so"
    shim.write_bytes(b"")
    monkeypatch.setattr(supervisor, "LOOPBACK_SHIM", shim)
    base = {"PATH": "/usr/bin", "LD_PRELOAD": "/opt/other.so", supervisor.BIND_IP_ENV: "1.2.3.4"}
    env = ros_env(11500, tmp_path, base=base)
    # loopback: the shim first (the user's preload kept), no address (the shim's loopback)
    assert env["LD_PRELOAD"] == f"{shim}:/opt/other.so"
    assert supervisor.BIND_IP_ENV not in env
    env = ros_env(11500, tmp_path, base=base, ros_ip="10.0.0.7")
    assert env["ROS_IP"] == env["ROS_HOSTNAME"] == "10.0.0.7"
    assert env["ROS_MASTER_URI"] == "http://10.0.0.7:11500"
    # --ros-ip: still preloaded, every wildcard bind on that address alone
    assert env["LD_PRELOAD"] == f"{shim}:/opt/other.so"
    assert env[supervisor.BIND_IP_ENV] == "10.0.0.7"
