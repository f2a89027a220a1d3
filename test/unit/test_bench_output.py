"""bench/run.py: every line it writes to stdout is one JSON object, everything else goes to stderr.

The fake benchmarks write to file descriptor 1 behind Python's back (os.write, as pybullet's C
code does: ``b3Warning[...]: base_link`` with no newline, glued to the next figure before the
fix), and one glues text before a figure through Python's own sys.stdout.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
RUN = ROOT / "bench" / "run.py"
sys.path.insert(0, str(RUN.parent))
import run as bench_run  # noqa: E402

C_WARNING = (
    "b3Warning[examples/Importers/ImportURDFDemo/BulletUrdfImporter.cpp,126]:\\n"
    "No inertial data for link, using mass=1, localinertiadiagonal = 1,1,1, identity local "
    "inertial frameb3Warning[examples/Importers/ImportURDFDemo/BulletUrdfImporter.cpp,126]:\\n"
    "base_link"
)

FAKE_C_LEVEL = f"""
import json, os, sys
def emit(metric, value):
    line = {{"bench": "fake", "metric": metric, "value": value, "unit": "x"}}
    print(json.dumps(line), flush=True)
os.write(1, b"{C_WARNING}")  # a C library's write to fd 1, no newline
emit("after_c_warning", 1.5)
print("# progress", file=sys.stderr)
os.write(1, b"{C_WARNING}")
emit("second", 2.0)
sys.stdout.write("plain text on stdout\\n")
emit("last", 3.25)
"""

# through Python's sys.stdout itself: only the runner's line splitting can save the figure
FAKE_GLUED = """
import json, sys
figure = {"bench": "glued", "metric": "m", "value": 7.0, "unit": "s", "note": "{braces}"}
sys.stdout.write("base_link" + json.dumps(figure) + "\\n")
sys.stdout.write("{not json " + json.dumps(dict(figure, metric="m2")) + "\\n")
sys.stdout.write(json.dumps(dict(figure, metric="a")) + json.dumps(dict(figure, metric="b")))
sys.stdout.write("\\n[1, 2]\\n")
"""

FAKE_FAILING = """
import json, sys
print(json.dumps({"bench": "failing", "metric": "before_failure", "value": 1, "unit": "x"}))
sys.exit(3)
"""


def run_bench(*args: str, timeout_s: float = 120.0, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(RUN), *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        cwd=ROOT,
        env={**os.environ, **env},
    )


def figures(stdout: str) -> list[dict]:
    """Every stdout line parsed as a JSON object (a parse error fails the test)."""
    lines = stdout.splitlines()
    parsed = [json.loads(line) for line in lines]
    assert all(isinstance(p, dict) for p in parsed), lines
    return parsed


@pytest.fixture()
def fake_benches(tmp_path: Path) -> Path:
    for name, body in (("c_level", FAKE_C_LEVEL), ("glued", FAKE_GLUED)):
        (tmp_path / f"bench_{name}.py").write_text(textwrap.dedent(body))
    return tmp_path


def test_split_figures_keeps_a_glued_figure():
    line = 'base_link{"bench": "emulator", "metric": "physics_rtf", "value": 6.341, "unit": "x"}\n'
    noise, found = bench_run.split_figures(line)
    assert noise == "base_link"
    assert [json.loads(f)["value"] for f in found] == [6.341]
    assert bench_run.split_figures('{"a": 1}') == ("", ['{"a": 1}'])
    assert bench_run.split_figures("no figure {here") == ("no figure {here", [])
    assert bench_run.split_figures("[1, 2]") == ("[1, 2]", [])  # JSON, but not an object


def test_every_stdout_line_is_json_and_no_figure_is_lost(fake_benches: Path):
    res = run_bench(str(fake_benches))
    assert res.returncode == 0, res.stderr
    got = [(f["bench"], f["metric"], f["value"]) for f in figures(res.stdout)]
    assert got == [
        ("fake", "after_c_warning", 1.5),
        ("fake", "second", 2.0),
        ("fake", "last", 3.25),
        ("glued", "m", 7.0),
        ("glued", "m2", 7.0),
        ("glued", "a", 7.0),
        ("glued", "b", 7.0),
    ]
    # the warnings and other text are kept, on stderr
    assert res.stderr.count("No inertial data for link") == 2
    assert "plain text on stdout" in res.stderr
    assert "# progress" in res.stderr
    assert "[1, 2]" in res.stderr and "{not json" in res.stderr
    assert "# bench_c_level" in res.stderr and "# bench_glued" in res.stderr


def test_one_script_path_and_a_failure_is_reported(tmp_path: Path):
    script = tmp_path / "bench_failing.py"
    script.write_text(textwrap.dedent(FAKE_FAILING))
    res = run_bench(str(script))
    assert res.returncode == 1
    assert [f["metric"] for f in figures(res.stdout)] == ["before_failure"]
    assert "# failed: bench_failing" in res.stderr


def test_a_name_that_matches_nothing_fails():
    res = run_bench("no_such_benchmark_name")
    assert res.returncode == 1
    assert res.stdout == ""
    assert "no benchmark matches" in res.stderr


def test_select_by_name_substring():
    names = [p.stem for p in bench_run.select(["controller"])]
    assert names == ["bench_controller"]
    assert len(bench_run.select([])) >= 5


def test_real_controller_benchmark_is_pure_json():
    """The fastest real benchmark through the runner (needs the ctest build's bench_update)."""
    exe = ROOT / "build" / "cpp" / "cpp_controller" / "bench_update"
    if not exe.exists():
        pytest.skip(f"{exe} not built (scripts/setup build)")
    t0 = time.monotonic()
    # no 30 s build of the C++ pinocchio reference from a unit test: used if already built
    res = run_bench("controller", timeout_s=300.0, BENCH_CONTROLLER_BUILD_REFERENCE="0")
    assert res.returncode == 0, res.stderr[-2000:]
    got = {f["metric"]: f for f in figures(res.stdout)}
    assert {f["bench"] for f in got.values()} == {"controller_update"}
    for metric in ("cpp_update_median", "cpp_update_p99", "python_update_median"):
        assert 0.0 < got[metric]["value"] < 1000.0, got[metric]  # [us] per update()
    assert "cpp_kdl_solvers_fk_jac_coriolis_median" in got
    assert got["python_update_median"]["reference"].startswith("pinocchio Python")
    if (ROOT / "build" / "pinocchio_ref" / "pinocchio_ref").exists():
        assert got["cpp_update_median"]["ratio"] > 0.0
    print(f"controller benchmark through bench/run.py: {time.monotonic() - t0:.1f} s")


def test_make_bench_writes_json_lines_only():
    """`make bench` itself (the set-up and the recipe included): stdout is JSON lines only."""
    if subprocess.run(["make", "-q", "build/stamps/build"], cwd=ROOT).returncode != 0:
        pytest.skip("the set-up is not up to date: `make bench` would rebuild inside a test")
    exe = ROOT / "build" / "cpp" / "cpp_controller" / "bench_update"
    if not exe.exists():
        pytest.skip(f"{exe} not built (scripts/setup build)")
    env = {**os.environ, "BENCH_CONTROLLER_BUILD_REFERENCE": "0"}
    env.pop("MAKEFLAGS", None)  # under `make test`: no jobserver or flags of the outer make
    res = subprocess.run(
        ["make", "--no-print-directory", "bench", "ARGS=controller"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=300.0,
        env=env,
    )
    assert res.returncode == 0, res.stderr[-2000:]
    got = figures(res.stdout)
    assert len(got) >= 5 and {f["bench"] for f in got} == {"controller_update"}
