"""ruff sees every Python file of the repository, the suffix-less nodes and scripts included
(`make test` runs `ruff check .`, so a lint error in nodes/ or scripts/ fails it)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _ruff() -> str:
    exe = Path(sys.executable).with_name("ruff")
    found = str(exe) if exe.exists() else shutil.which("ruff")
    if found is None:
        pytest.skip("ruff is not installed in this environment")
    return found


def _python_scripts() -> list[Path]:
    """Files without a .py suffix whose first line runs Python."""
    out = []
    for folder in ("nodes", "scripts"):
        for p in sorted((ROOT / folder).iterdir()):
            if p.is_file() and p.suffix != ".py":
                first = p.read_text(errors="replace").splitlines()[:1]
                if first and first[0].startswith("#!") and "python" in first[0]:
                    out.append(p)
    return out


def test_ruff_lints_the_suffix_less_nodes_and_scripts():
    scripts = _python_scripts()
    assert len(scripts) >= 8  # the eight nodes at least
    r = subprocess.run(
        [_ruff(), "check", "--show-files", "."], cwd=ROOT, capture_output=True, text=True
    )
    seen = {Path(line.strip()).resolve() for line in r.stdout.splitlines() if line.strip()}
    missing = [str(p.relative_to(ROOT)) for p in scripts if p.resolve() not in seen]
    assert not missing, f"ruff does not lint {missing}: add them to extend-include"


def test_a_lint_error_in_a_node_is_reported(tmp_path):
    # The same configuration on a copy of the layout: a node with an unused import fails.
    (tmp_path / "nodes").mkdir()
    (tmp_path / "pyproject.toml").write_text((ROOT / "pyproject.toml").read_text())
    (tmp_path / "nodes" / "bad_node").write_text("#!/usr/bin/env python3\nimport os\n")
    r = subprocess.run([_ruff(), "check", "."], cwd=tmp_path, capture_output=True, text=True)
    assert r.returncode != 0 and "F401" in r.stdout
