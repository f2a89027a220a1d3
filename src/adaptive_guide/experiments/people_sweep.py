"""The moving-people scenario library (config/scenarios/people_*.yaml) x pedestrian behaviours x
subjects, one run each, one line per run (issue 11's sweep; scripts/people_sweep is its CLI).

Each library scenario is written once per behaviour (``oblivious``: the pedestrian walks its
polyline whatever happens, the worst case; ``social``: Helbing & Molnar's social force, see
docs/emulator.md) as a variant YAML in the sweep's folder (every pedestrian's ``behaviour``
replaced, the name suffixed), then run through

- ``ros``: the full ROS graph (scripts/bringup, the obstacle_avoidance planner node, the legs
  tracker, real-time factor 1: the issue's targets are measured there), or
- ``in_process``: the same cores in one process (experiments.lane.run_trial with the PoC's
  :class:`~adaptive_guide.experiments.poc.PlannerTargets`, the obstacle_avoidance node's core),
  fast, for development.

The verdict of a run: ``ok`` when the goal is reached and there is no contact the robot could
have avoided (with social pedestrians: no contact at all); the figures come from report.json
(evaluation.report / evaluation.contacts).
"""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

import yaml

from adaptive_guide.robot_description import PACKAGE_ROOT

SCENARIO_DIR = PACKAGE_ROOT / "config" / "scenarios"
#: the library: every scenario file with this prefix
LIBRARY_PREFIX = "people_"
BEHAVIOURS = ("oblivious", "social")
#: sim seconds after the goal before a run counts as not reached (the longest library walk is
#: ~13 m at <= 0.5 m/s plus holds)
DEFAULT_TIMEOUT_S = 120.0
#: wall seconds per ROS run before the sweep gives up on it (startup + the run at RTF 1)
ROS_WALL_TIMEOUT_S = 600.0


@dataclass(frozen=True)
class RunSpec:
    scenario: str  # library name (the file's stem)
    behaviour: str  # oblivious | social
    subject: int  # emulated walker 1..12
    seed: int
    instance: int = 0  # 0: the library file; k > 0: perturb(..., k)

    @property
    def tag(self) -> str:
        """The run's name: scenario_behaviour[_i<k>]_s<subject>."""
        inst = f"_i{self.instance}" if self.instance else ""
        return f"{self.scenario}_{self.behaviour}{inst}_s{self.subject:02d}"


def library(names: Iterable[str] | None = None) -> list[Path]:
    """The library's scenario files (all people_*.yaml, or the named ones), sorted."""
    files = sorted(SCENARIO_DIR.glob(f"{LIBRARY_PREFIX}*.yaml"))
    if names is None:
        return files
    wanted = list(names)
    by_stem = {f.stem: f for f in files}
    missing = [n for n in wanted if n not in by_stem]
    if missing:
        raise ValueError(f"unknown library scenario(s) {missing}; have {sorted(by_stem)}")
    return [by_stem[n] for n in wanted]


#: other instances of a kind (--instances): speed x U(1 -/+ SPEED_SCALE), clipped to
#: [MIN_SPEED_MPS, MAX_SPEED_MPS]; the path shifted across the robot's line (the library walks
#: along x) by U(-/+ LATERAL_SHIFT_M); the start delay moved by U(-/+ DELAY_SHIFT_S), >= 0
SPEED_SCALE = 0.15
MIN_SPEED_MPS, MAX_SPEED_MPS = 0.6, 1.6
LATERAL_SHIFT_M = 0.2
DELAY_SHIFT_S = 1.5


def perturb(data: dict, instance: int) -> dict:
    """Another instance of the same kind: every pedestrian's speed, lateral offset and start
    delay drawn around the library's (seeded by ``instance``; 0 = the library file itself)."""
    import random

    if instance == 0:
        return data
    rng = random.Random(instance)
    for ped in data.get("pedestrians") or []:
        v = float(ped.get("speed_mps", 1.0)) * rng.uniform(1 - SPEED_SCALE, 1 + SPEED_SCALE)
        ped["speed_mps"] = round(min(max(v, MIN_SPEED_MPS), MAX_SPEED_MPS), 3)
        dy = rng.uniform(-LATERAL_SHIFT_M, LATERAL_SHIFT_M)
        ped["waypoints_m"] = [[float(x), round(float(y) + dy, 3)] for x, y in ped["waypoints_m"]]
        d = float(ped.get("start_delay_s", 0.0)) + rng.uniform(-DELAY_SHIFT_S, DELAY_SHIFT_S)
        ped["start_delay_s"] = round(max(d, 0.0), 2)
    return data


def write_variant(scenario_file: Path, behaviour: str, out_dir: Path, instance: int = 0) -> Path:
    """``scenario_file`` with every pedestrian's behaviour set to ``behaviour`` (and, for
    ``instance`` > 0, :func:`perturb`-ed), written to ``out_dir/<name>_<behaviour>[_i<k>].yaml``
    (its name suffixed the same way). Returns the path."""
    if behaviour not in BEHAVIOURS:
        raise ValueError(f"behaviour must be one of {BEHAVIOURS}, got {behaviour!r}")
    data = perturb(yaml.safe_load(Path(scenario_file).read_text()), instance)
    name = f"{data.get('name', Path(scenario_file).stem)}_{behaviour}"
    name += f"_i{instance}" if instance else ""
    data["name"] = name
    for ped in data.get("pedestrians") or []:
        ped["behaviour"] = behaviour
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


#: ISO/TS 15066: 140 N quasi-static on the hand (issue 12: the peak in every scenario) [N]
HAND_FORCE_LIMIT_N = 140.0


def verdict(report: dict, behaviour: str) -> str:
    """``ok`` or what failed (``not reached``, ``hand force N N`` above
    :data:`HAND_FORCE_LIMIT_N`, ``N stalls`` (issue 12), ``N avoidable contacts``, ``N
    contacts``)."""
    problems = []
    if not report.get("reached"):
        problems.append(f"not reached ({report.get('outcome', '?')})")
    total = int(report.get("collisions") or 0)
    avoidable = report.get("contacts_avoidable")
    avoidable = total if avoidable is None else int(avoidable)
    peak = report.get("max_hand_force_n")
    if peak is not None and peak > HAND_FORCE_LIMIT_N:
        problems.append(f"hand force {peak:.0f} N")
    stalls = (report.get("stalls") or {}).get("count") or 0
    if stalls:
        problems.append(f"{stalls} stalls")
    if behaviour == "social" and total:
        problems.append(f"{total} contacts")
    elif avoidable:
        problems.append(f"{avoidable} avoidable contacts")
    return "ok" if not problems else "; ".join(problems)


def run_ros(spec: RunSpec, scenario_yaml: Path, out_dir: Path, timeout_s: float) -> dict:
    """One run through scripts/bringup; its report.json (``outcome`` "error" and the stderr
    tail when the bringup failed to produce one)."""
    run_dir = out_dir / "runs" / spec.tag
    cmd = [
        sys.executable, str(PACKAGE_ROOT / "scripts" / "bringup"),
        "--scenario", str(scenario_yaml), "--subject", str(spec.subject),
        "--seed", str(spec.seed), "--condition", "adaptive", "--rtf", "1",
        "--timeout", f"{timeout_s:g}", "--no-bag", "--no-plots", "--out-dir", str(run_dir), "-q",
    ]  # fmt: skip
    proc = subprocess.run(
        cmd, capture_output=True, text=True, timeout=ROS_WALL_TIMEOUT_S, cwd=PACKAGE_ROOT
    )
    report_file = run_dir / "report.json"
    if not report_file.exists():
        return {"reached": False, "outcome": "error", "error": proc.stderr[-2000:]}
    return json.loads(report_file.read_text())


def run_in_process(spec: RunSpec, scenario_yaml: Path, timeout_s: float) -> dict:
    """One run in-process (the obstacle_avoidance node's core through PlannerTargets)."""
    from adaptive_guide.emulator import load_scenario
    from adaptive_guide.experiments.poc import planner_trial

    res, src = planner_trial(
        str(scenario_yaml),
        load_scenario(scenario_yaml),
        spec.subject,
        "adaptive",
        spec.seed,
        timeout_s,
    )
    rep = dict(res.report)
    rep["planner_text"] = src.text
    return rep


def line(spec: RunSpec, report: dict) -> str:
    """The one line printed per run."""

    def f(key: str, fmt: str) -> str:
        v = report.get(key)
        return "-" if v is None else format(v, fmt)

    parts = report.get("contacts_by_part") or {}
    by_part = ",".join(f"{k}{parts[k]}" for k in ("base", "arm", "person") if parts.get(k))
    return (
        f"{spec.scenario:28s} i{spec.instance} {spec.behaviour:9s} s{spec.subject:02d} "
        f"reached={bool(report.get('reached'))!s:5s} t={f('duration_s', '.1f')}s "
        f"contacts={report.get('collisions', '-')}[{by_part or '-'}] "
        f"avoidable={report.get('contacts_avoidable', '-')} "
        f"unavoidable={report.get('contacts_unavoidable', '-')} "
        f"people_clear={f('people_min_clearance_m', '.2f')}m "
        f"holds={report.get('holds', '-')}/{f('hold_time_s', '.1f')}s "
        f"hand_peak={f('max_hand_force_n', '.0f')}N "
        f"stalls={(report.get('stalls') or {}).get('count', '-')} "
        f"-> {verdict(report, spec.behaviour)}"
    )


def specs(
    scenarios: Sequence[Path],
    behaviours: Sequence[str],
    subjects: Sequence[int],
    instances: Sequence[int] = (0,),
) -> list[RunSpec]:
    """Every (scenario, instance, behaviour, subject); the seed is the subject's number."""
    return [
        RunSpec(f.stem, b, s, s, i)
        for f in scenarios
        for i in instances
        for b in behaviours
        for s in subjects
    ]


def summary(results: Sequence[tuple[RunSpec, dict]]) -> dict:
    """Counts over the sweep: runs, ok, reached, contacts (social), avoidable (oblivious)."""
    ok = [verdict(r, s.behaviour) == "ok" for s, r in results]
    social = [r for s, r in results if s.behaviour == "social"]
    oblivious = [r for s, r in results if s.behaviour == "oblivious"]
    return {
        "runs": len(results),
        "ok": sum(ok),
        "reached": sum(bool(r.get("reached")) for _, r in results),
        "social_contacts": sum(int(r.get("collisions") or 0) for r in social),
        "oblivious_avoidable_contacts": sum(
            int(r.get("contacts_avoidable", r.get("collisions")) or 0) for r in oblivious
        ),
        "oblivious_unavoidable_contacts": sum(
            int(r.get("contacts_unavoidable") or 0) for r in oblivious
        ),
        "failed": [s.tag for (s, _), k in zip(results, ok, strict=True) if not k],
    }
