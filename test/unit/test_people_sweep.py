"""The people sweep's pure parts: library variants, the verdict of a run, the summary."""

from __future__ import annotations

import yaml

from adaptive_guide.experiments import people_sweep as ps


def _scenario(tmp_path, peds):
    f = tmp_path / "people_x.yaml"
    f.write_text(yaml.safe_dump({"name": "people_x", "pedestrians": peds}))
    return f


def test_variant_sets_every_pedestrian_and_suffixes_the_name(tmp_path):
    f = _scenario(tmp_path, [{"speed_mps": 1.0, "behaviour": "oblivious"}, {"speed_mps": 0.8}])
    out = ps.write_variant(f, "social", tmp_path / "v")
    data = yaml.safe_load(out.read_text())
    assert out.name == "people_x_social.yaml"
    assert data["name"] == "people_x_social"
    assert [p["behaviour"] for p in data["pedestrians"]] == ["social", "social"]
    assert [p["speed_mps"] for p in data["pedestrians"]] == [1.0, 0.8]  # the rest kept


def test_variant_rejects_an_unknown_behaviour(tmp_path):
    import pytest

    with pytest.raises(ValueError, match="behaviour"):
        ps.write_variant(_scenario(tmp_path, []), "polite", tmp_path)


def test_verdict_social_counts_every_contact_oblivious_only_the_avoidable():
    rep = {"reached": True, "collisions": 1, "contacts_avoidable": 0, "contacts_unavoidable": 1}
    assert ps.verdict(rep, "oblivious") == "ok"  # the pedestrian walked into a robot at rest
    assert ps.verdict(rep, "social") == "1 contacts"
    rep = {"reached": True, "collisions": 2, "contacts_avoidable": 1}
    assert ps.verdict(rep, "oblivious") == "1 avoidable contacts"
    assert ps.verdict({"reached": False, "outcome": "timeout", "collisions": 0}, "social") == (
        "not reached (timeout)"
    )
    # a report without the split counts every contact as avoidable
    assert ps.verdict({"reached": True, "collisions": 3}, "oblivious") == "3 avoidable contacts"


def test_summary_and_specs():
    files = [ps.SCENARIO_DIR / "people_a.yaml", ps.SCENARIO_DIR / "people_b.yaml"]
    specs = ps.specs(files, ["oblivious", "social"], [1, 2])
    assert len(specs) == 8 and specs[0] == ps.RunSpec("people_a", "oblivious", 1, 1)
    reports = [{"reached": True, "collisions": 0, "contacts_avoidable": 0}] * 8
    reports[7] = {"reached": True, "collisions": 1, "contacts_avoidable": 0,
                  "contacts_unavoidable": 1}  # fmt: skip
    s = ps.summary(list(zip(specs, reports, strict=True)))
    assert s["runs"] == 8 and s["ok"] == 7 and s["social_contacts"] == 1
    assert s["failed"] == ["people_b_social_s02"]


def test_line_names_the_run_and_the_figures():
    spec = ps.RunSpec("people_doorway", "social", 3, 3)
    rep = {"reached": True, "duration_s": 31.24, "collisions": 0, "contacts_avoidable": 0,
           "contacts_unavoidable": 0, "people_min_clearance_m": 0.412, "holds": 2,
           "hold_time_s": 4.5}  # fmt: skip
    text = ps.line(spec, rep)
    for part in ("people_doorway", "social", "s03", "t=31.2s", "people_clear=0.41m",
                 "holds=2/4.5s", "-> ok"):  # fmt: skip
        assert part in text, (part, text)


def test_the_library_has_every_kind_of_the_issue():
    names = {f.stem for f in ps.library()}
    for kind in ("headon", "crossing_90", "crossing_45", "overtaking", "group", "stopping",
                 "doorway"):  # fmt: skip
        assert any(kind in n for n in names), (kind, names)


def test_other_instances_are_seeded_bounded_and_load_with_every_pedestrian(tmp_path):
    from adaptive_guide.emulator import load_scenario

    for f in ps.library():
        lib = yaml.safe_load(f.read_text())
        assert ps.perturb(yaml.safe_load(f.read_text()), 0) == lib  # instance 0: the file
        for k in (1, 2, 3):
            a = ps.perturb(yaml.safe_load(f.read_text()), k)
            assert a == ps.perturb(yaml.safe_load(f.read_text()), k)  # seeded
            for p0, p1 in zip(lib["pedestrians"], a["pedestrians"], strict=True):
                assert ps.MIN_SPEED_MPS <= p1["speed_mps"] <= ps.MAX_SPEED_MPS
                pairs = zip(p0["waypoints_m"], p1["waypoints_m"], strict=True)
                dy = {round(w1[1] - w0[1], 6) for w0, w1 in pairs}
                assert len(dy) == 1 and abs(dy.pop()) <= ps.LATERAL_SHIFT_M + 1e-3
                assert p1["start_delay_s"] >= 0.0
            path = ps.write_variant(f, "social", tmp_path, k)
            scn = load_scenario(path)
            assert scn.name == f"{lib['name']}_social_i{k}"
            # no pedestrian moved into a wall (the loader would drop it)
            assert len(scn.pedestrians) == len(lib["pedestrians"]), path


def test_verdict_fails_a_hand_force_over_the_iso_limit():
    ok = {"reached": True, "collisions": 0, "max_hand_force_n": 139.0}
    assert ps.verdict(ok, "social") == "ok"
    over = dict(ok, max_hand_force_n=141.0)
    assert ps.verdict(over, "oblivious") == "hand force 141 N"
    assert "hand_peak=141N" in ps.line(ps.RunSpec("people_doorway", "social", 1, 1, 0), over)


def test_verdict_fails_a_stall():
    rep = {"reached": True, "collisions": 0, "stalls": {"count": 2}}
    assert ps.verdict(rep, "social") == "2 stalls"
    assert "stalls=2" in ps.line(ps.RunSpec("people_doorway", "social", 1, 1, 0), rep)
