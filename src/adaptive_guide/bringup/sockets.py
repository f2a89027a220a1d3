"""Listening TCP sockets of a process tree, from /proc (Linux), ROS-free.

The loopback-only check of the graph (issue 15): each process's socket inodes
(``/proc/<pid>/fd`` links ``socket:[inode]``) are matched with the rows of
``/proc/<pid>/net/tcp`` and ``tcp6`` in state LISTEN (0A). Used by the ROS-level test and by
scripts/launch's check; nothing here signals or changes a process.
"""

from __future__ import annotations

import ipaddress
import os
import re
import subprocess
from collections.abc import Iterable
from dataclasses import dataclass

from adaptive_guide.bringup.supervisor import proc_stats

TCP_LISTEN = "0A"  # the kernel's TCP_LISTEN state, hex, in /proc/net/tcp


@dataclass(frozen=True)
class Listener:
    """One listening TCP socket: owner pid and command, bound address and port."""

    pid: int
    command: str
    address: str  # dotted IPv4 or IPv6 text
    port: int

    @property
    def loopback(self) -> bool:
        return ipaddress.ip_address(self.address).is_loopback


def _hex_address(text: str) -> str:
    """/proc/net/tcp's address (little-endian 32-bit words in hex) as text."""
    raw = bytes.fromhex(text)
    # each 4-byte word is in host (little-endian) order
    words = b"".join(raw[i : i + 4][::-1] for i in range(0, len(raw), 4))
    return str(ipaddress.ip_address(words))


def parse_proc_net_tcp(text: str, inodes: set[str] | None = None) -> list[tuple[str, int, str]]:
    """(address, port, inode) of the LISTEN rows of a /proc/net/tcp{,6} text, only those whose
    inode is in ``inodes`` if given."""
    out = []
    for line in text.splitlines()[1:]:
        f = line.split()
        if len(f) < 10 or f[3] != TCP_LISTEN:
            continue
        if inodes is not None and f[9] not in inodes:
            continue
        addr, port = f[1].split(":")
        out.append((_hex_address(addr), int(port, 16), f[9]))
    return out


def socket_inodes(pid: int) -> set[str]:
    """Inodes of the sockets ``pid`` holds open (empty if it is gone or not ours to read)."""
    inodes = set()
    try:
        fds = os.listdir(f"/proc/{pid}/fd")
    except OSError:
        return inodes
    for fd in fds:
        try:
            link = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if link.startswith("socket:["):
            inodes.add(link[len("socket:[") : -1])
    return inodes


def command_of(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return ""


def listening(pid: int) -> list[Listener]:
    """The listening TCP sockets (IPv4 and IPv6) that ``pid`` holds."""
    inodes = socket_inodes(pid)
    if not inodes:
        return []
    out = []
    for table in ("tcp", "tcp6"):
        try:
            with open(f"/proc/{pid}/net/{table}") as f:
                text = f.read()
        except OSError:
            continue
        out += [
            Listener(pid, command_of(pid), a, p) for a, p, _i in parse_proc_net_tcp(text, inodes)
        ]
    return out


def descendants(roots: Iterable[int]) -> set[int]:
    """``roots`` and every live process below them (by parent pid, from /proc/<pid>/stat):
    roslaunch starts rosmaster and rosout in sessions of their own, so a process group or a
    session would miss them."""
    children: dict[int, list[int]] = {}
    for pid, fields in proc_stats():
        children.setdefault(int(fields[1]), []).append(pid)
    seen: set[int] = set()
    todo = [int(r) for r in roots]
    while todo:
        pid = todo.pop()
        if pid in seen:
            continue
        seen.add(pid)
        todo += children.get(pid, [])
    return seen


def graph_listeners(roots: Iterable[int]) -> list[Listener]:
    """Every listening TCP socket of the process trees under ``roots``."""
    return [s for pid in sorted(descendants(roots)) for s in listening(pid)]


def non_loopback(listeners: Iterable[Listener]) -> list[Listener]:
    """The sockets that accept connections from outside this machine."""
    return [s for s in listeners if not s.loopback]


def local_ipv4() -> str | None:
    """This machine's first non-loopback IPv4 address (``ip -4 -o addr``), None if it has none
    (an address for ``--ros-ip``)."""
    try:
        text = subprocess.run(["ip", "-4", "-o", "addr"], capture_output=True, text=True).stdout
    except OSError:
        return None
    for addr in re.findall(r"inet (\d+\.\d+\.\d+\.\d+)/", text):
        if not addr.startswith("127."):
            return addr
    return None
