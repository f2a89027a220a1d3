"""Parameter sweeps without running a trial (issue 16 item 1): overrides by dotted keys
(converted, bounded, errors naming the full key), grid and seeded random designs, trial keys
(stable, and changed by any value of the resolved configuration), the result stores (a rerun
skips, a torn line from a killed sweep is skipped), the report's sensitivity numbers."""

from __future__ import annotations

import dataclasses
import json
import math

import pytest

from adaptive_guide.experiments.sweep import pending
from adaptive_guide.experiments.sweep_report import (
    levels,
    rows_varying,
    sensitivity,
    write_sweep_report,
)
from adaptive_guide.experiments.sweep_spec import (
    SWEEP_DIR,
    SweepSpec,
    design_points,
    load_base_config,
    load_sweep,
    nominal_point,
    override,
    plan_sweep,
)
from adaptive_guide.experiments.sweep_store import JsonlStore, ParquetStore, open_store
from adaptive_guide.params import ParamError


@pytest.fixture(scope="module")
def base():
    return load_base_config()


def _spec(**kw) -> SweepSpec:
    return SweepSpec(**{"subjects": [1], "conditions": ["adaptive"], **kw})


def test_override_sets_a_nested_field_converted_and_bounded(base):
    exp = override(base.experiment, "trial.timeout_s", 30, "experiment")
    assert exp.trial.timeout_s == 30.0 and isinstance(exp.trial.timeout_s, float)
    assert exp.validation == base.experiment.validation  # the rest untouched
    with pytest.raises(ParamError, match=r"^experiment\.trial\.timeout_s: 0\.5 is below"):
        override(base.experiment, "trial.timeout_s", 0.5, "experiment")
    with pytest.raises(ParamError, match=r"^experiment\.trial\.timeout: unknown parameter"):
        override(base.experiment, "trial.timeout", 30.0, "experiment")
    with pytest.raises(ParamError, match=r"^cartesian_impedance_controller\.max_force_n: 150"):
        override(base.controller, "max_force_n", 150.0, "cartesian_impedance_controller")
    with pytest.raises(ParamError, match="expected a number"):
        override(base.nodes.adaptive_pulling, "kx_n_per_m", "stiff", "adaptive_pulling")


def test_override_of_a_list_item_and_post_init_errors_name_the_key():
    from adaptive_guide.emulator.scenario import load_scenario

    sc = load_scenario("crossing_pedestrian")
    speed0 = sc.pedestrians[0].speed_mps
    new = override(sc, "pedestrians[0].speed_mps", speed0 + 0.25, "scenario")
    assert new.pedestrians[0].speed_mps == speed0 + 0.25 and sc.pedestrians[0].speed_mps == speed0
    with pytest.raises(ParamError, match=r"scenario\.pedestrians\[5\]"):
        override(sc, "pedestrians[5].speed_mps", 1.0, "scenario")


def test_plan_of_the_smoke_sweep(base):
    spec = load_sweep(SWEEP_DIR / "smoke.yaml")
    trials = plan_sweep(spec, base)
    assert len(trials) == 8  # the smoke sweep: at most 8 trials (issue 16), a 2 x 2 x 2 grid
    assert len({t.key for t in trials}) == 8  # every trial a configuration of its own
    assert [t.key for t in plan_sweep(spec, base)] == [t.key for t in trials]  # stable
    etas = {t.nodes.adaptive_pulling.ky_max_eta_n_per_m for t in trials}
    dstops = {t.nodes.adaptive_pulling.stop_distance_m for t in trials}
    assert etas == {200.0, 400.0} and dstops == {0.35, 0.5}
    assert all(t.experiment.trial.timeout_s == 60.0 and t.short for t in trials)
    assert {t.seed for t in trials} == {1, 2}  # seed + subject, as the validation study


def test_key_is_the_configuration_not_its_place_in_the_design(base):
    one = plan_sweep(_spec(axes={"adaptive_pulling.kx_n_per_m": [900.0, 1000.0]}), base)
    other = plan_sweep(_spec(axes={"adaptive_pulling.kx_n_per_m": [1000.0]}), base)
    plain = plan_sweep(_spec(), base)
    assert one[1].key == other[0].key == plain[0].key  # 1000 N/m is the config's own value
    assert one[0].key != one[1].key
    # any value of the base configuration changes the key, to the least bit
    vt = base.nodes.virtual_torques
    bumped = dataclasses.replace(
        base,
        nodes=dataclasses.replace(
            base.nodes,
            virtual_torques=dataclasses.replace(
                vt, desired_force_x_n=math.nextafter(vt.desired_force_x_n, 1e9)
            ),
        ),
    )
    assert plan_sweep(_spec(), bumped)[0].key != plain[0].key
    assert plan_sweep(_spec(conditions=["baseline"]), base)[0].key != plain[0].key


def test_walker_overrides_and_scales(base):
    from adaptive_guide.emulator import subject

    t = plan_sweep(_spec(subjects=[3], fixed={"walker_scale.turn_time_constant_s": 2.0,
                                              "walker.reaction_time_s": 0.3}), base)[0]  # fmt: skip
    assert t.walker.turn_time_constant_s == 2.0 * subject(3).turn_time_constant_s
    assert t.walker.reaction_time_s == 0.3
    assert t.walker.step_bias_rad == subject(3).step_bias_rad
    d = plan_sweep(_spec(subjects=[3], axes={"drift_scale": [2.0]}), base)[0]
    assert d.walker.step_bias_rad == 2.0 * subject(3).step_bias_rad
    with pytest.raises(ParamError, match=r"^walker\.subject_id"):
        plan_sweep(_spec(fixed={"walker.subject_id": 4}), base)
    with pytest.raises(ParamError, match=r"^walker_scale\.height: unknown parameter"):
        plan_sweep(_spec(fixed={"walker_scale.height": 2.0}), base)


def test_grid_and_random_designs():
    grid = design_points(_spec(axes={"a.x": [1, 2, 3], "b.y": ["p", "q"]}))
    assert (
        len(grid) == 6 and grid[0] == {"a.x": 1, "b.y": "p"} and grid[-1] == {"a.x": 3, "b.y": "q"}
    )
    axes = {
        "adaptive_pulling.kx_n_per_m": {"low": 500.0, "high": 1500.0},
        "virtual_torques.desired_force_x_n": {"low": 10.0, "high": 1000.0, "log": True},
        "walker_scale.turn_time_constant_s": [0.5, 1.0, 2.0],
    }
    pts = design_points(_spec(design="random", samples=200, random_seed=7, axes=axes))
    assert pts == design_points(_spec(design="random", samples=200, random_seed=7, axes=axes))
    assert pts != design_points(_spec(design="random", samples=200, random_seed=8, axes=axes))
    kx = [p["adaptive_pulling.kx_n_per_m"] for p in pts]
    f = [p["virtual_torques.desired_force_x_n"] for p in pts]
    assert 500.0 <= min(kx) and max(kx) <= 1500.0
    assert 10.0 <= min(f) and max(f) <= 1000.0
    below_100 = sum(v < 100.0 for v in f) / len(f)
    assert 0.35 < below_100 < 0.65  # log-uniform: half the draws in the first decade of two
    assert {p["walker_scale.turn_time_constant_s"] for p in pts} == {0.5, 1.0, 2.0}


def test_one_at_a_time_moves_one_axis_from_the_nominal_and_reports_only_those_points():
    spec = _spec(design="one_at_a_time", axes={"a.x": [1.0, 0.5, 2.0], "b.y": [10, 20]})
    pts = design_points(spec)
    assert pts == [
        {"a.x": 1.0, "b.y": 10},
        {"a.x": 0.5, "b.y": 10},
        {"a.x": 2.0, "b.y": 10},
        {"a.x": 1.0, "b.y": 20},
    ]
    nominal = nominal_point(spec)
    assert nominal == {"a.x": 1.0, "b.y": 10} and nominal_point(_spec()) is None
    rows = [{"param.a.x": p["a.x"], "param.b.y": p["b.y"], "condition": "baseline",
             "outside_footprint_walking_pct": 10.0 * p["a.x"] + p["b.y"]} for p in pts]  # fmt: skip
    # a.x's effect from the points with b.y nominal: 0.5 -> 15, 1 -> 20, 2 -> 30
    assert [r["param.a.x"] for r in rows_varying(rows, "a.x", nominal)] == [1.0, 0.5, 2.0]
    sens = sensitivity(rows, ["a.x", "b.y"], nominal)
    assert sens["a.x"]["baseline"]["outside_footprint_walking_pct"]["mean_per_level"] == [
        15.0,
        20.0,
        30.0,
    ]
    assert sens["b.y"]["baseline"]["outside_footprint_walking_pct"]["mean_per_level"] == [
        20.0,
        30.0,
    ]
    with pytest.raises(ValueError, match="one_at_a_time"):
        _spec(design="oat")


def test_a_bad_sweep_file_names_the_key_and_the_file(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\naxes:\n  adaptive_puling.kx_n_per_m: [1.0]\n")
    with pytest.raises(ParamError, match=r"adaptive_puling\.kx_n_per_m: unknown parameter "
                       r"section .*bad\.yaml"):  # fmt: skip
        load_sweep(bad)
    bad.write_text("name: bad\naxes:\n  adaptive_pulling.kx_n_per_m: 1000.0\n")
    with pytest.raises(ParamError, match=r"sweep/axes/adaptive_pulling\.kx_n_per_m: expected"):
        load_sweep(bad)
    bad.write_text("name: bad\nconditions: [fast]\n")
    with pytest.raises(ParamError, match="conditions"):
        load_sweep(bad)
    bad.write_text("name: bad\nsubject: [1]\n")
    with pytest.raises(ParamError, match=r"^sweep/subject: unknown parameter"):
        load_sweep(bad)


def _row(key: str, **kw) -> dict:
    return {"key": key, "condition": "adaptive", "subject": 1, "mean_abs_py_m": 0.1,
            "contacts": [{"part": "arm"}], "nan": float("nan"), **kw}  # fmt: skip


def test_jsonl_store_skips_what_is_done_and_a_torn_line(tmp_path):
    path = tmp_path / "s.jsonl"
    st = open_store(path)
    assert isinstance(st, JsonlStore) and st.append(_row("a")) and not st.append(_row("a"))
    with open(path, "a") as f:
        f.write('{"key": "b", "mean_ab')  # a sweep killed in the middle of a write
    again = JsonlStore(path)
    assert again.done() == {"a"}
    assert again.append(_row("c"))
    rows = JsonlStore(path).rows()
    assert [r["key"] for r in rows] == ["a", "c"] and rows[0]["nan"] is None
    assert rows[0]["contacts"] == [{"part": "arm"}]


def test_parquet_store_round_trip(tmp_path):
    st = open_store(tmp_path / "s.parquet")
    assert isinstance(st, ParquetStore)
    assert st.append(_row("a", x=1)) and st.append(_row("b", x=2.5)) and not st.append(_row("a"))
    rows = ParquetStore(tmp_path / "s.parquet").rows()
    assert [r["key"] for r in rows] == ["a", "b"] and [r["x"] for r in rows] == [1, 2.5]
    assert rows[0]["contacts"] == [{"part": "arm"}] and rows[0]["nan"] is None
    assert ParquetStore(tmp_path / "s.parquet").done() == {"a", "b"}
    with pytest.raises(ValueError, match=r"jsonl or \.parquet"):
        open_store(tmp_path / "s.csv")


def test_pending_skips_stored_and_repeated_keys(base):
    trials = plan_sweep(_spec(axes={"adaptive_pulling.kx_n_per_m": [1000.0, 900.0, 1000.0]}), base)
    assert len(trials) == 3 and trials[0].key == trials[2].key
    assert [t.key for t in pending(trials, set())] == [trials[0].key, trials[1].key]
    assert [t.key for t in pending(trials, {trials[0].key})] == [trials[1].key]


def test_sensitivity_numbers_and_report_files(tmp_path):
    rows = []
    for k, eta in enumerate((100.0, 200.0, 300.0, 400.0)):
        for s in (1, 2):
            rows.append({"key": f"{k}{s}", "condition": "adaptive", "subject": s,
                         "param.eta": eta, "param.mode": "ab"[s - 1],
                         "mean_abs_py_m": 0.5 - eta / 1000.0 + 0.01 * s,
                         "outside_footprint_walking_pct": 0.0, "max_hand_force_n": eta / 10.0,
                         "time_to_goal_s": None})  # fmt: skip
    sens = sensitivity(rows, ["eta", "mode"])
    a = sens["eta"]["adaptive"]
    assert sens["eta"]["levels"] == ["100", "200", "300", "400"]
    assert a["mean_abs_py_m"]["spearman_rho"] == pytest.approx(-1.0, abs=0.2)
    assert a["max_hand_force_n"]["spearman_rho"] == pytest.approx(1.0)
    assert a["mean_abs_py_m"]["mean_per_level"] == pytest.approx([0.415, 0.315, 0.215, 0.115])
    # the spread across the two subjects of each level (0.01 * s: s = 1, 2)
    assert a["mean_abs_py_m"]["min_per_level"] == pytest.approx([0.41, 0.31, 0.21, 0.11])
    assert a["mean_abs_py_m"]["max_per_level"] == pytest.approx([0.42, 0.32, 0.22, 0.12])
    assert a["outside_footprint_walking_pct"]["spearman_rho"] is None  # constant
    assert a["time_to_goal_s"]["mean_per_level"] == [None] * 4
    assert (
        a["time_to_goal_s"]["min_per_level"] == a["time_to_goal_s"]["max_per_level"] == [None] * 4
    )
    assert sens["mode"]["levels"] == ["a", "b"] and sens["mode"]["adaptive"]["mean_abs_py_m"][
        "spearman_rho"] is None  # fmt: skip
    write_sweep_report(rows, ["eta", "mode"], tmp_path / "rep")
    for name in ("trials.csv", "sensitivity.json", "sens_eta.png", "sens_mode.png",
                 "heat_eta__mode.png"):  # fmt: skip
        assert (tmp_path / "rep" / name).stat().st_size > 0, name
    assert json.loads((tmp_path / "rep" / "sensitivity.json").read_text()) == sens
    lv, labels, pos = levels([float(i) for i in range(30)])  # a random design's values: bins
    assert len(labels) == 6 and min(lv) == 0 and max(lv) == 5 and len(pos) == 6
