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
