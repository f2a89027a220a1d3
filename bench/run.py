"""Run every benchmark (bench/bench_*.py), each in its own process; they print JSON lines.

Usage: python bench/run.py [name-substring ...]   (e.g. `make bench ARGS=controller`)
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def main(argv: list[str]) -> int:
    here = Path(__file__).resolve().parent
    scripts = sorted(here.glob("bench_*.py"))
    if argv:
        scripts = [s for s in scripts if any(a in s.stem for a in argv)]
    failed = []
    for s in scripts:
        print(f"# {s.stem}", file=sys.stderr, flush=True)
        rc = subprocess.call([sys.executable, str(s)])
        if rc != 0:
            failed.append(s.stem)
    if failed:
        print(f"# failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
