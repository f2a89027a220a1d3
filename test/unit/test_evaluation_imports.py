"""The package layout: evaluation is ROS-free and below bringup, ros and experiments; bringup
imports nothing from ros or experiments (no cycle hidden by a local import)."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import adaptive_guide

PKG = Path(adaptive_guide.__file__).resolve().parent


def _imports(path: Path, module_level_only: bool = False, package: str | None = None) -> set[str]:
    """Absolute module names imported by a file (relative imports resolved in ``package``,
    by default the file's own)."""
    tree = ast.parse(path.read_text())
    nodes = tree.body if module_level_only else list(ast.walk(tree))
    pkg = package or ".".join(("adaptive_guide", *path.relative_to(PKG).parent.parts))
    out = set()
    for n in nodes:
        if isinstance(n, ast.Import):
            out |= {a.name for a in n.names}
        elif isinstance(n, ast.ImportFrom):
            if n.level:
                base = pkg.rsplit(".", n.level - 1)[0] if n.level > 1 else pkg
                mod = f"{base}.{n.module}" if n.module else base
            else:
                mod = n.module
            out.add(mod)
            # `from adaptive_guide import ros` imports the module adaptive_guide.ros
            out |= {f"{mod}.{a.name}" for a in n.names}
    return out


def _offending(subpackage: str, banned: tuple[str, ...], module_level_only: bool) -> dict:
    bad = {}
    for f in sorted((PKG / subpackage).glob("*.py")):
        hits = [
            m
            for m in _imports(f, module_level_only)
            if any(m == b or m.startswith(b + ".") for b in banned)
        ]
        if hits:
            bad[f.name] = sorted(hits)
    return bad


def test_the_import_scanner_sees_imports(tmp_path):
    # run_monitor imports rospy and the evaluation: the scanner must report both
    found = _imports(PKG / "ros" / "run_monitor.py")
    assert "rospy" in found and "adaptive_guide.evaluation.judge" in found
    # a submodule imported by name, locally, is seen too
    f = tmp_path / "probe.py"
    f.write_text("def f():\n    from adaptive_guide import ros\n    from . import judge\n")
    found = _imports(f, package="adaptive_guide.bringup")
    assert {"adaptive_guide.ros", "adaptive_guide.bringup.judge"} <= found


def test_evaluation_imports_no_ros_bringup_or_experiments():
    banned = (
        "rospy", "rosgraph", "roslib", "rosbag", "tf2_ros", "adaptive_guide.ros",
        "adaptive_guide.bringup", "adaptive_guide.experiments",
    )  # fmt: skip
    assert _offending("evaluation", banned, module_level_only=False) == {}


def test_bringup_imports_nothing_from_ros_or_experiments():
    banned = ("rospy", "adaptive_guide.ros", "adaptive_guide.experiments")
    # anywhere in the file, local imports included: a local import would hide a cycle
    assert _offending("bringup", banned, module_level_only=False) == {}


def test_run_monitor_judges_with_the_evaluation_not_the_bringup():
    found = _imports(PKG / "ros" / "run_monitor.py")
    assert not [m for m in found if m.startswith("adaptive_guide.bringup")]
    assert "adaptive_guide.evaluation.clearance" in found


def test_importing_evaluation_and_bringup_loads_no_ros_module():
    mods = [f"adaptive_guide.evaluation.{f.stem}" for f in (PKG / "evaluation").glob("*.py")]
    mods += [f"adaptive_guide.bringup.{f.stem}" for f in (PKG / "bringup").glob("*.py")]
    code = (
        "import sys, importlib\n"
        f"for m in {sorted(mods)!r}: importlib.import_module(m)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] in ('rospy', 'rosgraph')"
        " or m.startswith(('adaptive_guide.ros', 'adaptive_guide.experiments')))\n"
        "print(bad)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr
