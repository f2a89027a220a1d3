"""Reporting of one bringup run: report.json, trace.csv, resources.json, the plots and the
summary text, ROS-free.

The figures of the walk come from :func:`adaptive_guide.evaluation.report.compute_report`, each
computed once; :func:`run_report` adds the run's own keys. ``outside_footprint_after_entry_pct``
(the bringup's name) is the same number as ``outside_footprint_walking_pct`` (the experiments'
name): both names stay in report.json. ``events`` are the emulator's fault events (start, end)
and ``stalls`` the spells of a still base while no fault was active
(:func:`adaptive_guide.evaluation.stalls.find_stalls`). ``contacts`` (per part and body,
unavoidable or not), ``people_min_clearance_m`` and ``holds`` come from the monitor's
:class:`~adaptive_guide.evaluation.contacts.ContactLog` and status texts, through
``compute_report`` as well.
"""

from __future__ import annotations

import csv
import json
import math
import subprocess
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from adaptive_guide.bringup.config import BringupParams
from adaptive_guide.bringup.run_folder import RunFolder
from adaptive_guide.emulator.scenario import Scenario
from adaptive_guide.evaluation.fault_response import fault_keys
from adaptive_guide.evaluation.judge import REACHED
from adaptive_guide.evaluation.report import compute_report, finite_or_none
from adaptive_guide.evaluation.safety_log import safety_stops
from adaptive_guide.evaluation.trace import RunTrace
from adaptive_guide.robot_description import PACKAGE_ROOT

TRACE_COLUMNS = (
    "t_s base_x_m base_y_m base_yaw_rad human_x_m human_y_m hdes_x_m hdes_y_m "
    "hdes_yaw_rad eedes_x_m eedes_y_m hand_force_n clearance_m p_sat_x_m p_sat_y_m "
    "k_y_n_per_m alpha_base"
).split()


@dataclass
class RunTiming:
    """Wall (monotonic) and sim instants [s] of a run; None where the run did not get there."""

    wall0_s: float
    goal_wall_s: float | None = None
    sim_goal_s: float | None = None
    wall_end_s: float | None = None
    sim_end_s: float | None = None

    @property
    def walk_wall_s(self) -> float | None:
        """Wall time of the walk, from the goal to the outcome."""
        ok = self.wall_end_s and self.goal_wall_s
        return (self.wall_end_s - self.goal_wall_s) if ok else None

    @property
    def walk_sim_s(self) -> float | None:
        """Sim time of the walk, from the goal to the outcome."""
        if self.sim_end_s is None or self.sim_goal_s is None:
            return None
        return self.sim_end_s - self.sim_goal_s

    @property
    def startup_wall_s(self) -> float | None:
        return (self.goal_wall_s - self.wall0_s) if self.goal_wall_s else None


def _fmt(v: float | None) -> str:
    return "" if v is None else f"{v:.5g}"


def _cells(v: Sequence[float] | None, width: int) -> list[str]:
    return [_fmt(None if v is None else x) for x in (v or (None,) * width)]


def write_trace_csv(trace: RunTrace, path: Path) -> None:
    """The trace, one sample a row (:data:`TRACE_COLUMNS`; an empty cell is a missing value)."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(TRACE_COLUMNS)
        for i, t in enumerate(trace.t_s):
            w.writerow(
                [_fmt(t), *map(_fmt, trace.base[i])]
                + _cells(trace.human[i], 2)
                + _cells(trace.human_desired[i], 3)
                + _cells(trace.ee_desired[i], 2)
                + [_fmt(trace.hand_force_n[i]), _fmt(trace.clearance_m[i])]
                + _cells(trace.p_sat[i], 2)
                + [_fmt(trace.k_y_n_per_m[i]), _fmt(trace.alpha_base[i])]
            )


def summarize_status(changes: list[tuple[float, str]]) -> dict:
    """/legs_tracker/status changes: how many of each, and the first few (t [s], status)."""
    counts: dict[str, int] = {}
    for _t, st in changes:
        counts[st] = counts.get(st, 0) + 1
    return {"changes": len(changes), "counts": counts, "first": [list(c) for c in changes[:10]]}


def git_commit() -> str | None:
    """The checkout's short commit (None outside git)."""
    try:
        out = subprocess.run(
            ["git", "-C", str(PACKAGE_ROOT), "rev-parse", "--short", "HEAD"],
            capture_output=True,
            text=True,
            timeout=5,
        )
        return out.stdout.strip() or None
    except (OSError, subprocess.SubprocessError):
        return None


def _monitor_keys(extras: dict) -> dict:
    """The report's keys from the monitor's snapshot (RunMonitor.snapshot)."""
    part = extras.get("part_min_clearance_m", {})
    te = extras.get("tracking_error") or {}
    return {
        "goal_sent_sim_s": extras.get("goal_sent_s"),
        "events": list(extras.get("events") or []),
        "safety_stops": safety_stops(
            extras.get("safety_state") or [],
            extras["goal_sent_s"] if extras.get("goal_sent_s") is not None else -math.inf,
        ),
        "min_clearance_base_m": part.get("base"),
        "min_clearance_arm_m": part.get("arm"),
        "min_clearance_person_m": part.get("person"),
        "planner_status": extras.get("planner_status"),
        "goals_reached": extras.get("goals_reached"),
        "tracking_error_mean_m": (te["sum_m"] / te["n"]) if te.get("n") else None,
        "tracking_error_max_m": te.get("max_m") if te.get("n") else None,
        # when and where the largest error was: a lock on something else shows here
        "tracking_error_max_at": te.get("max_at") if te.get("n") else None,
        "tracker_status": summarize_status(extras.get("tracker_status") or []),
    }


def run_report(
    cfg: BringupParams,
    scenario: Scenario,
    trace: RunTrace,
    extras: dict,
    *,
    run_id: str,
    outcome: str,
    reason: str,
    goal: Sequence[float],
    timing: RunTiming,
    death: dict | None = None,
    patrol: bool = False,
    patrol_plan: dict | None = None,
    resources: dict | None = None,
    bag: str | None = None,
    fault: dict | None = None,
) -> dict:
    """report.json of a run (NaN/inf as null): the figures of the walk and the run's keys."""
    report = compute_report(
        trace,
        scenario=scenario.name,
        subject=cfg.subject_id,
        condition=cfg.condition,
        reached=outcome == REACHED,
        contact_m=cfg.contact_m,
        contacts=extras.get("contacts"),
        status_texts=extras.get("status_texts") or (),
    )
    walk_wall, walk_sim = timing.walk_wall_s, timing.walk_sim_s
    report.update(
        run_id=run_id,
        outcome=outcome,
        reason=reason,
        planner=cfg.planner,
        human_pose_source=cfg.human_pose_source,
        safety_supervisor=cfg.safety_supervisor,
        seed=cfg.seed,
        goal=list(goal),
        timeout_s=cfg.timeout_s,
        real_time_factor=cfg.real_time_factor,
        achieved_real_time_factor=(walk_sim / walk_wall) if walk_wall and walk_sim else None,
        wall_s=walk_wall,
        startup_wall_s=timing.startup_wall_s,
        # one number, two names (module docstring)
        outside_footprint_after_entry_pct=report["outside_footprint_walking_pct"],
        **_monitor_keys(extras),
        patrol=patrol,
        planner_text=extras.get("planner_text"),
        node_death=death,
        message_counts=extras.get("message_counts"),
        resources=resources,
        bag=bag,
        commit=git_commit(),
    )
    # the trace ends at the outcome, so every still spell in it is before the goal was reached
    # the stalls, and how the base answered each fault: stopped within 0.5 s, resumed within 3 s
    report.update(fault_keys(report["events"], trace.t_s, trace.base))
    if patrol_plan is not None:
        report["patrol_plan"] = patrol_plan
    if extras.get("patrol_goals") is not None:
        report["patrol_goals"] = patrol_goal_rows(
            extras["patrol_goals"], report.get("contacts") or [], report.get("stalls") or {}
        )
        report["goals_total"] = len(patrol_plan["goals"]) if patrol_plan else None
    if fault is not None:
        report["fault"] = fault
    return finite_or_none(report)


def patrol_goal_rows(goals: list[dict], contacts: list[dict], stalls: dict) -> list[dict]:
    """The monitor's patrol goals (evaluation.patrol.GoalRecord) with the contact episodes and
    stalls that started during each goal's leg (sim times [sent_s, end_s]; an open leg runs to
    the end)."""
    intervals = stalls.get("intervals") or []
    rows = []
    for g in goals:
        t0, t1 = g["sent_s"], g["end_s"] if g.get("end_s") is not None else math.inf
        leg_contacts = [c for c in contacts if t0 <= c.get("start_s", -math.inf) <= t1]
        leg_stalls = [iv for iv in intervals if t0 <= iv[0] <= t1]
        rows.append({**g, "contacts": len(leg_contacts), "stalls": len(leg_stalls)})
    return rows


def write_run_files(
    folder: RunFolder, report: dict, trace: RunTrace, resource_samples: list
) -> None:
    """report.json, resources.json and trace.csv into the run folder."""
    folder.report.write_text(json.dumps(report, indent=1) + "\n")
    folder.resources.write_text(json.dumps(finite_or_none(resource_samples), indent=1) + "\n")
    write_trace_csv(trace, folder.trace_csv)


def write_plots(
    folder: RunFolder,
    trace: RunTrace,
    scenario: Scenario,
    extras: dict,
    map_msg: Any = None,
    log: Callable[[str], None] = print,
) -> None:
    """xy.png and timeseries.png (a failing plot is logged: it must not lose the report)."""
    if not trace.t_s:
        return
    from adaptive_guide.bringup import plots  # matplotlib only when plots are asked for

    try:
        plots.plot_xy(trace, scenario, folder.xy_plot, extras, map_msg=map_msg)
        plots.plot_timeseries(trace, folder.time_plot)
    except Exception as e:
        log(f"bringup: plots failed: {type(e).__name__}: {e}")


def _people_lines(report: dict) -> list[str]:
    """The summary's contacts (by part, unavoidable or not, the bodies touched), people
    clearance and holds."""
    by = report.get("contacts_by_part") or {}
    contacts = report.get("contacts") or []
    bodies = sorted({f"{c['part']}-{c['body']}" for c in contacts})
    people = report.get("people_min_clearance_m")
    return [
        f"  contacts       {len(contacts)}: base {by.get('base', 0)}, arm {by.get('arm', 0)}, "
        f"person {by.get('person', 0)} ({report.get('contacts_unavoidable', 0)} unavoidable, "
        f"{report.get('contacts_avoidable', 0)} avoidable)"
        + (f": {', '.join(bodies[:6])}{' ...' if len(bodies) > 6 else ''}" if bodies else ""),
        f"  people         min clearance {'n/a' if people is None else f'{people:.2f} m'}, "
        f"holds {report.get('holds', 0)} ({report.get('hold_time_s') or 0.0:.1f} s)",
    ]


def format_summary(report: dict, folder: RunFolder) -> str:
    """The summary text (summary.txt, printed by scripts/bringup); its last line is the run
    folder."""

    def f(key, unit="", nd=2):
        v = report.get(key)
        return "n/a" if v is None else (f"{v:.{nd}f}{unit}" if isinstance(v, float) else f"{v}")

    lines = [
        f"run {report['run_id']}: {report['scenario']}, subject {report['subject']}, "
        f"{report['condition']}, planner {report['planner']}",
        f"  outcome        {report['outcome']} ({report['reason']})",
        f"  reached        {report['reached']} in {f('duration_s', ' s', 1)} sim "
        f"({f('wall_s', ' s', 1)} wall, real-time factor {f('achieved_real_time_factor', '', 2)})",
        f"  path length    base {f('path_length_m', ' m')}, person "
        f"{f('human_path_length_m', ' m')}",
        f"  collisions     {report['collisions']}, min clearance {f('min_clearance_m', ' m')} "
        f"(base {f('min_clearance_base_m', ' m')}, arm {f('min_clearance_arm_m', ' m')}, "
        f"person {f('min_clearance_person_m', ' m')})",
        f"  person         outside the swept footprint {f('outside_footprint_pct', ' %', 1)} "
        f"({f('outside_footprint_after_entry_pct', ' %', 1)} once inside), "
        f"|p_y| mean {f('mean_abs_py_m', ' m', 3)} max {f('max_abs_py_m', ' m', 3)}",
        f"  hand force     max {f('max_hand_force_n', ' N', 1)}",
        *_people_lines(report),
    ]
    lines += _patrol_lines(report)
    events, stalls = report.get("events") or [], report.get("stalls") or {}
    if report.get("safety_stops"):
        stops = report["safety_stops"]
        first = ", ".join(f"{s['reason']}@{s['start_s']:.1f}s" for s in stops[:4])
        lines.append(f"  safety stops   {len(stops)}: {first}{' ...' if len(stops) > 4 else ''}")
    if events or stalls.get("count"):
        kinds = ", ".join(
            f"{e['kind']}@{e['t_s']:.1f}s" for e in events if e.get("t_s") is not None
        )
        lines.append(f"  fault events   {len(events)}{': ' + kinds if kinds else ''}")
        lines.append(f"  stalls         {stalls.get('count', 0)} {stalls.get('intervals', [])}")
        fr = report.get("fault_response") or {}
        if fr.get("faults"):
            lines.append(
                f"  fault answer   stopped within {f_opt(fr['max_stopped_after_s'])} s "
                f"(late: {fr['late_stops'] or 'none'}), resumed within "
                f"{f_opt(fr['max_resumed_after_s'])} s (late: {fr['late_resumes'] or 'none'}), "
                f"max deceleration {f_opt(fr['max_decel_mps2'])} m/s^2"
            )
    if report.get("node_death"):
        d = report["node_death"]
        lines.append(
            f"  node died      {d['nodes']}: base stopped {d['base_stopped']} "
            f"after {d['stop_time_s'] if d['stop_time_s'] is not None else 'n/a'} s"
        )
    names = [p.name for p in (folder.report, folder.xy_plot, folder.time_plot, folder.bag)]
    files = " ".join(n for n in names if n == "report.json" or (folder.root / n).exists())
    lines.append(f"  files          {files} logs/ in {folder.root}")
    lines.append(str(folder.root))
    return "\n".join(lines)


def _patrol_lines(report: dict) -> list[str]:
    """The summary's patrol: goals reached of the total and one line per goal."""
    goals = report.get("patrol_goals")
    if not goals:
        return []
    total = report.get("goals_total") or len(goals)
    n_ok = sum(1 for g in goals if g.get("reached"))
    if (report.get("patrol_plan") or {}).get("kind") == "loop":
        lines = [f"  patrol         {n_ok} goals reached (a loop of {total})"]
    else:
        lines = [f"  patrol         {n_ok} of {total} goals reached"]
    for g in goals[:50]:
        x, y = g["goal"][0], g["goal"][1]
        dur = "n/a" if g.get("duration_s") is None else f"{g['duration_s']:.1f} s"
        lines.append(
            f"    goal {g['index'] + 1:3d} ({x:6.2f}, {y:6.2f}) {g.get('outcome') or 'active':8s} "
            f"{dur:>8s} {g['path_length_m']:6.1f} m, contacts {g['contacts']}, "
            f"stalls {g['stalls']}"
        )
    return lines


def f_opt(x: float | None, digits: int = 2) -> str:
    """A number for the summary, "n/a" for None."""
    return "n/a" if x is None else f"{x:.{digits}f}"
