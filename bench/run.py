"""Run every benchmark (bench/bench_*.py), each in its own process; stdout is pure JSON lines.

Usage: python bench/run.py [name-substring | script.py | directory ...]
  (e.g. `make bench ARGS=controller`; a directory runs its bench_*.py, a path runs that script)

Every line this runner writes to stdout is one JSON object (a benchmark figure); everything
else a benchmark prints (progress, pybullet's C-level URDF warnings) goes to stderr. Two layers
keep it so, because C libraries write to file descriptor 1 behind Python's back, without a
newline (``b3Warning[...]: base_link`` then glued to the next figure):

1. each benchmark runs under :func:`_run_child`, which points fd 1 at stderr and gives Python's
   ``sys.stdout`` a duplicate of the real stdout: C-level output goes to stderr, figures printed
   by Python go to the pipe;
2. the runner reads that pipe line by line and routes each line with :func:`split_figures`: a
   JSON object goes to stdout, anything else to stderr, and a line with text glued before a JSON
   object is split so the figure is kept.
"""

from __future__ import annotations

import json
import os
import runpy
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
_CHILD_FLAG = "--run-one"
_DECODER = json.JSONDecoder()


def split_figures(line: str) -> tuple[str, list[str]]:
    """Split one output line into (noise, figures): the JSON objects in it, left to right, and
    the text around them. A line that is one JSON object is all figure; text glued before (or
    between) objects, e.g. a C-level warning written without a newline, is noise."""
    text = line.rstrip("\r\n")
    noise: list[str] = []
    figures: list[str] = []
    i = 0
    while (start := text.find("{", i)) >= 0:
        try:
            obj, end = _DECODER.raw_decode(text, start)
        except json.JSONDecodeError:
            obj, end = None, start + 1
        if isinstance(obj, dict):
            noise.append(text[i:start])
            figures.append(text[start:end])
        else:
            noise.append(text[i:end])
        i = end
    noise.append(text[i:])
    return "".join(noise), figures


def _run_child(script: Path) -> None:
    """Run ``script`` as __main__ with fd 1 pointed at stderr and sys.stdout at the real stdout."""
    figures = os.fdopen(os.dup(1), "w", buffering=1, encoding="utf-8")  # line-buffered
    sys.stdout.flush()
    os.dup2(2, 1)  # C-level writes to fd 1 (pybullet's warnings) now land on stderr
    sys.stdout = figures
    sys.argv = [str(script)]
    sys.path[0] = str(script.parent)  # as `python script.py` would have it
    try:
        runpy.run_path(str(script), run_name="__main__")
    finally:
        figures.flush()


def _run_one(script: Path) -> int:
    """Run one benchmark; its figures to our stdout, the rest to our stderr. Returns its code."""
    proc = subprocess.Popen(
        [sys.executable, str(Path(__file__).resolve()), _CHILD_FLAG, str(script)],
        stdout=subprocess.PIPE,
        text=True,
        encoding="utf-8",
        errors="replace",
    )
    assert proc.stdout is not None
    for line in proc.stdout:
        noise, figures = split_figures(line)
        if noise.strip():
            print(noise, file=sys.stderr, flush=True)
        for figure in figures:
            print(figure, flush=True)
    return proc.wait()


def select(args: list[str], here: Path = HERE) -> list[Path]:
    """The benchmark scripts named by ``args``: paths (a script, or a directory's bench_*.py) or
    substrings of the names in ``here``; no args = every bench_*.py in ``here``."""
    if not args:
        return sorted(here.glob("bench_*.py"))
    scripts: list[Path] = []
    names = [a for a in args if not Path(a).exists()]
    for a in args:
        p = Path(a)
        if p.is_dir():
            scripts += sorted(p.resolve().glob("bench_*.py"))
        elif p.is_file():
            scripts.append(p.resolve())
    if names:
        scripts += [s for s in sorted(here.glob("bench_*.py")) if any(n in s.stem for n in names)]
    return scripts


def main(argv: list[str]) -> int:
    if argv[:1] == [_CHILD_FLAG]:
        _run_child(Path(argv[1]))
        return 0
    scripts = select(argv)
    if not scripts:
        print(f"# no benchmark matches {argv}", file=sys.stderr)
        return 1
    failed = []
    for s in scripts:
        print(f"# {s.stem}", file=sys.stderr, flush=True)
        if _run_one(s) != 0:
            failed.append(s.stem)
    if failed:
        print(f"# failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
