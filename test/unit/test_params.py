"""Typed parameter loading: errors name the key's full name."""

from __future__ import annotations

from dataclasses import dataclass

import pytest

from adaptive_guide.impedance_config import ImpedanceControllerParams
from adaptive_guide.params import ParamError, from_mapping, load_yaml, param
from adaptive_guide.robot_description import PACKAGE_ROOT


@dataclass(frozen=True)
class Inner:
    gain: float = param(1.0, lo=0.0, hi=2.0)


@dataclass(frozen=True)
class Example:
    rate_hz: float = param(10.0, lo=0.0, lo_open=True)
    topics: list[str] = param(["/a", "/b"])
    enabled: bool = param(True)
    inner: Inner = param(Inner())


def test_defaults_and_overrides():
    p = from_mapping(Example, {"rate_hz": 5, "inner": {"gain": 0.5}})
    assert p.rate_hz == 5.0 and isinstance(p.rate_hz, float)
    assert p.inner.gain == 0.5 and p.topics == ["/a", "/b"]


@pytest.mark.parametrize(
    ("data", "message"),
    [
        ({"rate_hz": 0.0}, "/node/rate_hz: 0.0 is below its minimum"),
        ({"rate_hz": "fast"}, "/node/rate_hz: expected a number"),
        ({"rate_hz": float("nan")}, "/node/rate_hz: NaN"),
        ({"enabled": 1}, "/node/enabled: expected true or false"),
        ({"topics": "/a"}, "/node/topics: expected a list"),
        ({"inner": {"gain": 3.0}}, "/node/inner/gain: 3.0 is above its maximum 2.0"),
        ({"rate_hz": 1.0, "ratehz": 2.0}, "/node/ratehz: unknown parameter"),
    ],
)
def test_errors_name_the_full_key(data, message):
    with pytest.raises(ParamError) as e:
        from_mapping(Example, data, namespace="/node")
    assert str(e.value).startswith(message)


def test_strict_mode_requires_every_key():
    with pytest.raises(ParamError, match=r"^/node/topics: missing parameter"):
        from_mapping(Example, {"rate_hz": 1.0}, namespace="/node", strict=True)


def test_yaml_errors_name_the_file(tmp_path):
    bad = tmp_path / "x.yaml"
    bad.write_text("rate_hz: [1, 2\n")
    with pytest.raises(ParamError, match=r"x\.yaml: cannot read"):
        load_yaml(Example, bad)
    bad.write_text("rate_hz: -1\ntopics: []\nenabled: true\ninner: {gain: 1}\n")
    with pytest.raises(ParamError, match=r"/n/rate_hz: .* \(in .*x.yaml\)"):
        load_yaml(Example, bad, namespace="/n")


def test_controller_yaml_is_complete_and_valid():
    p = load_yaml(
        ImpedanceControllerParams,
        PACKAGE_ROOT / "config" / "cartesian_impedance_controller.yaml",
        namespace="/cartesian_impedance_controller",
    )
    assert p.translational_stiffness_n_per_m == [1000.0, 0.0, 500.0]  # Sec. III-A
    with pytest.raises(ParamError, match="needs 3 values"):
        from_mapping(ImpedanceControllerParams, {"translational_stiffness_n_per_m": [1.0]})
