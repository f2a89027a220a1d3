"""bringup/sockets.py: listening sockets of a process tree from /proc (issue 15)."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time

from adaptive_guide.bringup.sockets import (
    Listener,
    descendants,
    graph_listeners,
    local_ipv4,
    non_loopback,
    parse_proc_net_tcp,
)

# two LISTEN rows (0.0.0.0:45903 and 127.0.0.1:46235) and one ESTABLISHED row, as the kernel
# writes them (rosout's XML-RPC and TCPROS servers before the bind shim)
PROC_NET_TCP = """\
  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode
   0: 00000000:B34F 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 111 1 0
   1: 0100007F:B49B 00000000:0000 0A 00000000:00000000 00:00000000 00000000     0        0 222 1 0
   2: 0100007F:B49B 0100007F:D431 01 00000000:00000000 00:00000000 00000000     0        0 333 1 0
"""
# ::1 port 8080 listening, and :: port 80
PROC_NET_TCP6 = """\
  sl  local_address                         rem st tx:rx tr:tm retr uid timeout inode
   0: 00000000000000000000000001000000:1F90 0:0 0A 0:0 00:0 0 0 0 444 1 0
   1: 00000000000000000000000000000000:0050 0:0 0A 0:0 00:0 0 0 0 555 1 0
"""


def test_parse_listen_rows_ipv4():
    rows = parse_proc_net_tcp(PROC_NET_TCP)
    assert rows == [("0.0.0.0", 45903, "111"), ("127.0.0.1", 46235, "222")]
    assert parse_proc_net_tcp(PROC_NET_TCP, {"222"}) == [("127.0.0.1", 46235, "222")]


def test_parse_listen_rows_ipv6():
    rows = parse_proc_net_tcp(PROC_NET_TCP6)
    assert rows == [("::1", 8080, "444"), ("::", 80, "555")]


def test_non_loopback_flags_wildcard_and_network_addresses():
    socks = [
        Listener(1, "a", "0.0.0.0", 1),
        Listener(1, "a", "127.0.0.1", 2),
        Listener(1, "a", "127.0.1.1", 3),
        Listener(1, "a", "::1", 4),
        Listener(1, "a", "::", 5),
        Listener(1, "a", "192.168.1.7", 6),
    ]
    assert [s.port for s in non_loopback(socks)] == [1, 5, 6]


def test_graph_listeners_finds_a_child_listening_on_loopback():
    code = (
        "import socket, time; s = socket.socket(); s.bind(('127.0.0.1', 0)); s.listen(); "
        "print(s.getsockname()[1], flush=True); time.sleep(30)"
    )
    parent = subprocess.Popen(
        [
            sys.executable,
            "-c",
            f"import subprocess, sys; subprocess.run([sys.executable, '-c', {code!r}])",
        ],
        stdout=subprocess.PIPE,
        text=True,
        start_new_session=True,  # its own process group: the cleanup reaches the grandchild
    )
    try:
        port = int(parent.stdout.readline())
        deadline = time.monotonic() + 10.0
        while len(descendants([parent.pid])) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        found = graph_listeners([parent.pid])
        assert [(s.address, s.port) for s in found] == [("127.0.0.1", port)]
        assert found[0].pid != parent.pid  # the grandchild's, found through the parent pid
        assert non_loopback(found) == []
    finally:
        os.killpg(parent.pid, signal.SIGKILL)
        parent.wait()


def test_own_process_socket_is_listed():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        assert ("127.0.0.1", port) in [(x.address, x.port) for x in graph_listeners([os.getpid()])]


# a process that binds a TCP socket as ``sys.argv[1]`` asks and prints where it listens
BIND_AND_SAY = """
import socket, sys
family = socket.AF_INET6 if ":" in sys.argv[1] else socket.AF_INET
with socket.socket(family, socket.SOCK_STREAM) as s:
    s.bind((sys.argv[1], 0))
    s.listen(1)
    print(s.getsockname()[0])
"""


def _bound_address(address: str, bind_ip: str | None) -> str:
    import pytest

    from adaptive_guide.bringup.supervisor import BIND_IP_ENV, LOOPBACK_SHIM

    if not LOOPBACK_SHIM.exists():
        pytest.fail(f"{LOOPBACK_SHIM} not built (make setup builds it)")
    env = {k: v for k, v in os.environ.items() if k != BIND_IP_ENV}
    env["LD_PRELOAD"] = str(LOOPBACK_SHIM)
    if bind_ip is not None:
        env[BIND_IP_ENV] = bind_ip
    r = subprocess.run([sys.executable, "-c", BIND_AND_SAY, address], env=env,
                       capture_output=True, text=True, timeout=30)  # fmt: skip
    assert r.returncode == 0, r.stderr
    return r.stdout.strip()


def test_bind_shim_puts_wildcard_binds_on_loopback_or_the_asked_address():
    # without an address (the bringup's default) a wildcard bind listens on loopback only
    assert _bound_address("0.0.0.0", None) == "127.0.0.1"
    assert _bound_address("::", None) == "::1"
    # an address that is not IPv4 falls back to loopback (the safe side), never the wildcard
    assert _bound_address("0.0.0.0", "eth0") == "127.0.0.1"
    # a bind to a given address is untouched
    assert _bound_address("127.0.0.1", "127.0.0.2") == "127.0.0.1"
    ip = local_ipv4()
    if ip is not None:  # --ros-ip ADDR: that interface alone, not every one
        assert _bound_address("0.0.0.0", ip) == ip
        assert _bound_address("::", ip) == f"::ffff:{ip}"
    # another loopback address stands in for an interface where the machine has none
    assert _bound_address("0.0.0.0", "127.0.0.2") == "127.0.0.2"
