"""A parameter sweep on a real Dask cluster on loopback (issue 16 item 1): a `dask scheduler`
and two `dask worker` processes (127.0.0.1, free ports, stopped by PID) run a 6-trial sweep
(short trajectory) through `scripts/experiment --sweep --scheduler`; one worker is killed
(SIGKILL) once the first trial is stored. Every trial ends up in the store once, and each
trial's report equals, to the bit, the same configuration run here in-process. A rerun skips
all six."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from adaptive_guide.bringup.supervisor import free_port
from adaptive_guide.robot_description import PACKAGE_ROOT

DASK = Path(sys.executable).parent / "dask"
SWEEP = """
name: dask_test
design: grid
short: true
subjects: [1, 2, 3]
seeds: [0]
conditions: [adaptive]
fixed:
  walker_scale.turn_time_constant_s: 1.2
axes:
  adaptive_pulling.ky_max_eta_n_per_m: [250.0, 400.0]
"""


def _env() -> dict:
    # as docs/experiments.md starts a cluster's workers (sweep.WORKER_CONFIG)
    return dict(os.environ, OMP_NUM_THREADS="1", MPLBACKEND="Agg", PYTHONUNBUFFERED="1",
                DASK_DISTRIBUTED__WORKER__PROFILE__ENABLED="False",
                DASK_DISTRIBUTED__ADMIN__TICK__INTERVAL="1s",
                DASK_DISTRIBUTED__ADMIN__TICK__LIMIT="30s",
                DASK_DISTRIBUTED__WORKER__MEMORY__MONITOR_INTERVAL="1s",
                DASK_DISTRIBUTED__ADMIN__SYSTEM_MONITOR__INTERVAL="1s",
                DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION="1.0")  # fmt: skip


def _stop(proc: subprocess.Popen) -> None:
    """Stop one process we started, by its PID: TERM, then KILL."""
    if proc.poll() is None:
        os.kill(proc.pid, signal.SIGTERM)
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGKILL)
            proc.wait(timeout=10)


def _rows(store: Path) -> list[dict]:
    if not store.exists():
        return []
    return [json.loads(line) for line in store.read_text().splitlines() if line.strip()]


def _wait_for_workers(address: str, n: int, timeout_s: float) -> None:
    from dask.distributed import Client

    with Client(address, timeout=timeout_s) as c:
        c.wait_for_workers(n, timeout=timeout_s)


def _figures(row: dict) -> dict:
    from adaptive_guide.experiments.sweep import MACHINE_KEYS

    rep = json.loads(row["report_json"])
    return {k: v for k, v in rep.items() if k not in MACHINE_KEYS}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    """(scheduler address, {name: worker process}); everything stopped by PID afterwards."""
    logs = tmp_path_factory.mktemp("dask_logs")
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs: list[subprocess.Popen] = []

    def start(args: list[str], log: str) -> subprocess.Popen:
        f = open(logs / log, "w")  # kept open for the process's lifetime
        p = subprocess.Popen([str(DASK), *args], stdout=f, stderr=subprocess.STDOUT,
                             env=_env(), cwd=PACKAGE_ROOT)  # fmt: skip
        procs.append(p)
        return p

    try:
        # idle/death timeouts: should this test itself be killed, they end on their own
        start(["scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard",
               "--idle-timeout", "300s"], "scheduler.log")  # fmt: skip
        workers = {}
        for name in ("wa", "wb"):
            workers[name] = start(
                ["worker", address, "--nthreads", "1", "--nworkers", "1", "--no-nanny",
                 "--host", "127.0.0.1", "--no-dashboard", "--death-timeout", "60s", "--name", name],
                f"{name}.log",
            )  # fmt: skip
        _wait_for_workers(address, 2, 60.0)
        yield address, workers
    finally:
        for p in reversed(procs):
            _stop(p)


def test_sweep_on_two_workers_one_killed_equals_in_process(cluster, tmp_path):
    from adaptive_guide.experiments.sweep import run_config
    from adaptive_guide.experiments.sweep_spec import load_base_config, load_sweep, plan_sweep

    address, workers = cluster
    spec_file = tmp_path / "dask_test.yaml"
    spec_file.write_text(SWEEP)
    store = tmp_path / "store.jsonl"
    cmd = [sys.executable, str(PACKAGE_ROOT / "scripts" / "experiment"), "--sweep",
           str(spec_file), "--scheduler", address, "--store", str(store),
           "--no-progress"]  # fmt: skip
    sweep = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env=_env(), cwd=PACKAGE_ROOT)  # fmt: skip
    try:
        t_end = time.monotonic() + 180.0
        while not _rows(store) and sweep.poll() is None and time.monotonic() < t_end:
            time.sleep(0.05)
        first = _rows(store)
        assert len(first) >= 1 and sweep.poll() is None, "no trial stored before the sweep ended"
        victim = workers["wa"]
        assert victim.poll() is None
        os.kill(victim.pid, signal.SIGKILL)  # mid-sweep: it dies with its running trial
        victim.wait(timeout=10)
        killed_at = time.time()

        # meanwhile (one core is free now): the same trials, in this process
        trials = plan_sweep(load_sweep(spec_file), load_base_config())
        assert len(trials) == 6 and len({t.key for t in trials}) == 6
        ref = {t.key: _figures(run_config(t)) for t in trials}

        out, err = sweep.communicate(timeout=240)
    finally:
        _stop(sweep)
    assert sweep.returncode == 0, err[-3000:]
    assert out.strip().splitlines()[-1] == str(store.resolve())
    assert "6 ran, 0 already stored, 0 failed" in out
    rows = _rows(store)
    assert sorted(r["key"] for r in rows) == sorted(ref)  # each trial once, none lost
    # counted by the same clock as "after": a trial stored between reading ``first`` and the
    # kill was in neither count (a CI run: 4 == 6 - 1)
    n_at_kill = sum(r["stored_unix_s"] <= killed_at for r in rows)
    assert n_at_kill < 6
    after = [r for r in rows if r["stored_unix_s"] > killed_at]
    survivor = f":{workers['wb'].pid}"
    assert len(after) == 6 - n_at_kill and all(r["worker"].endswith(survivor) for r in after)
    for r in rows:
        assert _figures(r) == ref[r["key"]], r["key"]
        assert r["reached"] is True and r["mean_abs_py_m"] > 0.0
    # the overrides reached the trials: eta changes the figures of a subject
    by = {(r["subject"], r["param.adaptive_pulling.ky_max_eta_n_per_m"]): r for r in rows}
    assert by[(1, 250.0)]["mean_abs_py_m"] != by[(1, 400.0)]["mean_abs_py_m"]

    again = subprocess.run(cmd, capture_output=True, text=True, env=_env(), cwd=PACKAGE_ROOT,
                           timeout=120)  # fmt: skip
    assert again.returncode == 0, again.stderr[-2000:]
    assert "0 ran, 6 already stored" in again.stdout
    assert len(_rows(store)) == 6
    rep = store.parent / "store_report"
    assert (rep / "sens_adaptive_pulling.ky_max_eta_n_per_m.png").stat().st_size > 0
    assert (rep / "trials.csv").read_text().count("\n") == 7
