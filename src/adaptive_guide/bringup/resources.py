"""CPU time and resident memory of the bringup's processes (per process group), from /proc.

ROS-free, Linux only (elsewhere the samples are empty). A sample sums every live process of a
group, so roscore counts rosmaster and rosout too.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping
from dataclasses import dataclass, field

TICKS_PER_S = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100
PAGE_KB = (os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096) // 1024


def _stat(pid: int) -> tuple[int, float] | None:
    """(process group, user + system CPU [s]) of ``pid``."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            s = f.read()
    except OSError:
        return None
    rest = s[s.rfind(")") + 2 :].split()  # fields after "pid (comm)"
    pgrp = int(rest[2])
    cpu = (int(rest[11]) + int(rest[12])) / TICKS_PER_S
    return pgrp, cpu


def _rss_mb(pid: int) -> float:
    try:
        with open(f"/proc/{pid}/statm") as f:
            return int(f.read().split()[1]) * PAGE_KB / 1024.0
    except (OSError, IndexError, ValueError):
        return 0.0


def sample_groups(
    groups: Mapping[str, int], singles: Mapping[str, int] | None = None
) -> dict[str, dict[str, float]]:
    """{name: {"cpu_s", "rss_mb", "procs"}} for each process group id in ``groups`` and each
    single process id in ``singles`` (e.g. the bringup itself, whose group is its caller's)."""
    by_pgid = {pgid: name for name, pgid in groups.items()}
    out = {name: {"cpu_s": 0.0, "rss_mb": 0.0, "procs": 0} for name in groups}
    if not os.path.isdir("/proc"):
        return out
    for name, pid in (singles or {}).items():
        st = _stat(pid)
        if st is not None:
            out[name] = {"cpu_s": st[1], "rss_mb": _rss_mb(pid), "procs": 1}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        st = _stat(int(entry))
        if st is None or st[0] not in by_pgid:
            continue
        o = out[by_pgid[st[0]]]
        o["cpu_s"] += st[1]
        o["rss_mb"] += _rss_mb(int(entry))
        o["procs"] += 1
    return out


@dataclass
class ResourceLog:
    """Samples over a run: wall time, sim time and one :func:`sample_groups` each."""

    period_s: float
    samples: list[dict] = field(default_factory=list)
    _next: float = 0.0

    def maybe_sample(self, groups: Mapping[str, int], sim_t_s: float, force: bool = False) -> None:
        now = time.monotonic()
        if not force and now < self._next:
            return
        self._next = now + self.period_s
        procs = sample_groups(groups, {"bringup": os.getpid()})
        self.samples.append({"wall_s": now, "sim_s": sim_t_s, "procs": procs})

    def summary(self) -> dict:
        """Per process: CPU share of one core over the run [%] and resident memory at the first
        and last sample [MB] (the start sample is the first one after the graph came up)."""
        if len(self.samples) < 2:
            return {"samples": len(self.samples), "procs": {}}
        a, b = self.samples[0], self.samples[-1]
        wall = max(b["wall_s"] - a["wall_s"], 1e-9)
        sim = b["sim_s"] - a["sim_s"]
        procs = {}
        for name, pb in b["procs"].items():
            pa = a["procs"].get(name, {"cpu_s": 0.0, "rss_mb": 0.0})
            peak = max(s["procs"].get(name, {}).get("rss_mb", 0.0) for s in self.samples)
            procs[name] = {
                "cpu_pct": 100.0 * (pb["cpu_s"] - pa["cpu_s"]) / wall,
                "rss_start_mb": pa["rss_mb"],
                "rss_end_mb": pb["rss_mb"],
                "rss_peak_mb": peak,
            }
        return {
            "samples": len(self.samples),
            "wall_s": wall,
            "sim_s": sim,
            "real_time_factor": sim / wall,
            "procs": procs,
        }
