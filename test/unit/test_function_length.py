"""No function in src/ or nodes/ is longer than 80 lines (def line to last line): a longer one
mixes concerns (issue 10 split obstacle_avoidance's 206-line main, the TEB's 185-line _terms)."""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
MAX_LINES = 80


def _python_files() -> list[Path]:
    files = sorted((ROOT / "src").rglob("*.py"))
    for p in sorted((ROOT / "nodes").iterdir()):
        if p.is_file() and p.read_text(errors="replace").startswith("#!/usr/bin/env python"):
            files.append(p)
    return files


def _long_functions(path: Path, root: Path = ROOT, max_lines: int = MAX_LINES) -> list[str]:
    tree = ast.parse(path.read_text(), filename=str(path))
    return [
        f"{path.relative_to(root)}:{n.lineno} {n.name} ({n.end_lineno - n.lineno + 1} lines)"
        for n in ast.walk(tree)
        if isinstance(n, ast.FunctionDef | ast.AsyncFunctionDef)
        and n.end_lineno - n.lineno + 1 > max_lines
    ]


def test_no_function_over_80_lines():
    files = _python_files()
    assert len(files) > 50 and any(f.parent.name == "nodes" for f in files)
    long = [hit for f in files for hit in _long_functions(f)]
    assert not long, "split these functions: " + "; ".join(long)


def test_the_counter_sees_a_long_function(tmp_path):
    def method(name: str, n_body: int) -> str:  # def line + n_body lines
        return f"    def {name}(self):\n" + "".join(f"        x{i} = {i}\n" for i in range(n_body))

    src = "class C:\n" + method("at_limit", MAX_LINES - 1) + method("over", MAX_LINES)
    (tmp_path / "m.py").write_text(src)
    line_of_over = 2 + MAX_LINES
    assert _long_functions(tmp_path / "m.py", root=tmp_path) == [
        f"m.py:{line_of_over} over ({MAX_LINES + 1} lines)"
    ]
