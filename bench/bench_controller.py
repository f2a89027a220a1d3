"""Benchmark of the Cartesian impedance controller's update() (issue 2, `make bench`).

Median and p99 of update() over >= 100k calls, from C++ (build/cpp/.../bench_update) and from
Python (the pybind11 binding), side by side in the same run with pinocchio computing Jacobian +
Coriolis + gravity (computeFrameJacobian + nonLinearEffects) on the same model and states: in
C++ (bench/pinocchio_ref, built here against the pin wheel's C++ library) and in Python. Prints
JSON lines (INTERFACES.md); ratios are ours / pinocchio.

BENCH_CONTROLLER_BUILD_REFERENCE=0 skips building the C++ pinocchio reference when it is not
built yet (about 30 s, once): its figures and the C++ ratios are then left out (the output test
in test/unit uses it; `make bench` builds it).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from adaptive_guide import robot_description as rd
from adaptive_guide.impedance_config import make_controller

ROOT = Path(__file__).resolve().parents[1]
CALLS = 200_000
PY_CALLS = 100_000
BENCH = "controller_update"


def emit(metric, value, unit, reference=None, ref_value=None):
    line = {"bench": BENCH, "metric": metric, "value": round(float(value), 4), "unit": unit}
    if reference is not None and ref_value:
        line["reference"] = reference
        line["ratio"] = round(float(value) / float(ref_value), 3)
    print(json.dumps(line), flush=True)


def states(n=1000):
    rng = np.random.default_rng(7)
    q = rd.DEFAULT_ARM_POSTURE + rng.normal(0.0, 0.3, (n, 7))
    dq = rng.normal(0.0, 0.3, (n, 7))
    return q, dq


def cmeel_prefix() -> Path:
    import cmeel

    return Path(cmeel.__path__[0]).parent / "cmeel.prefix"


def pinocchio_cpp(states_file: Path) -> dict | None:
    """Build (once) and run the C++ pinocchio reference; None if it cannot be built here."""
    build = ROOT / "build" / "pinocchio_ref"
    exe = build / "pinocchio_ref"
    prefix = cmeel_prefix()
    if not exe.exists():
        if os.environ.get("BENCH_CONTROLLER_BUILD_REFERENCE", "1") == "0":
            why = "BENCH_CONTROLLER_BUILD_REFERENCE=0"
            print(f"# pinocchio C++ reference not built ({why})", file=sys.stderr)
            return None
        r = subprocess.run(
            ["cmake", "-S", str(ROOT / "bench" / "pinocchio_ref"), "-B", str(build),
             f"-DCMAKE_PREFIX_PATH={prefix}"],
            capture_output=True, text=True,
        )  # fmt: skip
        if r.returncode == 0:
            r = subprocess.run(["cmake", "--build", str(build)], capture_output=True, text=True)
        if r.returncode != 0:
            print(f"# pinocchio C++ reference not built: {r.stderr[-400:]}", file=sys.stderr)
            return None
    env = dict(os.environ, LD_LIBRARY_PATH=str(prefix / "lib"))
    out = subprocess.run(
        [str(exe), str(rd.URDF_PATH), str(states_file), str(CALLS)],
        capture_output=True, text=True, env=env, check=True,
    )  # fmt: skip
    return {d["metric"]: d["value"] for d in map(json.loads, out.stdout.splitlines())}


def ours_cpp(states_file: Path) -> dict:
    exe = ROOT / "build" / "cpp" / "cpp_controller" / "bench_update"
    out = subprocess.run(
        [str(exe), str(CALLS), str(states_file)], capture_output=True, text=True, check=True
    )
    return {d["metric"]: d["value"] for d in map(json.loads, out.stdout.splitlines())}


def percentiles(ns):
    ns = np.asarray(ns)
    return float(np.median(ns)) * 1e-3, float(np.percentile(ns, 99)) * 1e-3


def python_side(qs, dqs):
    c = make_controller()
    clock = time.perf_counter_ns
    n = len(qs)
    ours = np.empty(PY_CALLS)
    for i in range(PY_CALLS):
        k = i % n
        t0 = clock()
        c.update(qs[k], dqs[k], 1e-3)
        ours[i] = clock() - t0
    model = pin.buildModelFromUrdf(str(rd.URDF_PATH))
    data = model.createData()
    ee = model.getFrameId(rd.EE_LINK)
    ref = np.empty(PY_CALLS)
    for i in range(PY_CALLS):
        k = i % n
        t0 = clock()
        pin.computeFrameJacobian(model, data, qs[k], ee, pin.LOCAL_WORLD_ALIGNED)
        pin.nonLinearEffects(model, data, qs[k], dqs[k])
        ref[i] = clock() - t0
    return percentiles(ours), percentiles(ref)


def main() -> int:
    qs, dqs = states()
    with tempfile.TemporaryDirectory() as tmp:
        states_file = Path(tmp) / "states.txt"
        np.savetxt(states_file, np.hstack([qs, dqs]))
        ours = ours_cpp(states_file)
        ref = pinocchio_cpp(states_file)
    ref_name = "pinocchio C++ computeFrameJacobian+nonLinearEffects, same states"
    ref_med = ref["median"] if ref else None
    ref_p99 = ref["p99"] if ref else None
    emit("cpp_update_median", ours["update_median"], "us", ref_name, ref_med)
    emit("cpp_update_p99", ours["update_p99"], "us", ref_name, ref_p99)
    if ref:
        emit("cpp_pinocchio_median", ref_med, "us")
    emit(
        "cpp_kdl_solvers_fk_jac_coriolis_median",
        ours["kdl_fk_jac_coriolis_median"],
        "us",
        ref_name,
        ref_med,
    )
    (py_med, py_p99), (pp_med, pp_p99) = python_side(qs, dqs)
    py_ref = "pinocchio Python computeFrameJacobian+nonLinearEffects, same states"
    emit("python_update_median", py_med, "us", py_ref, pp_med)
    emit("python_update_p99", py_p99, "us", py_ref, pp_p99)
    emit("python_pinocchio_median", pp_med, "us")
    return 0


if __name__ == "__main__":
    sys.exit(main())
