"""Typed, validated parameters: one frozen dataclass per node, loaded from one YAML file.

A field declares its unit in its name (``max_speed_mps``) and its bounds with :func:`param`.
:func:`from_mapping` checks every key: a missing key (in strict mode), an unknown key, a wrong
type or an out-of-range value raises :class:`ParamError` naming the key's full name, e.g.
``/legs_tracker/coherence_threshold_m``, so a node stops at start with a clear message.
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Mapping
from pathlib import Path
from typing import Any, TypeVar

import yaml

T = TypeVar("T")


class ParamError(ValueError):
    """A bad, missing or unknown parameter; the message starts with the key's full name."""


def param(
    default: Any = dataclasses.MISSING,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    doc: str = "",
) -> Any:
    """A dataclass field with bounds ``lo <= value <= hi`` (``lo < value`` if ``lo_open``).

    Lists are checked element-wise. Mutable defaults (lists) are copied per instance.
    """
    meta = {"lo": lo, "hi": hi, "lo_open": lo_open, "doc": doc}
    if isinstance(default, list):
        return dataclasses.field(default_factory=lambda: list(default), metadata=meta)
    return dataclasses.field(default=default, metadata=meta)


def _check_number(key: str, value: Any, meta: Mapping[str, Any]) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise ParamError(f"{key}: expected a number, got {value!r}")
    value = float(value)
    if math.isnan(value):
        raise ParamError(f"{key}: NaN is not a valid value")
    lo, hi = meta.get("lo"), meta.get("hi")
    if lo is not None and (value <= lo if meta.get("lo_open") else value < lo):
        raise ParamError(f"{key}: {value} is below its minimum {lo}")
    if hi is not None and value > hi:
        raise ParamError(f"{key}: {value} is above its maximum {hi}")
    return value


def _convert(key: str, value: Any, tp: Any, meta: Mapping[str, Any]) -> Any:
    origin = typing.get_origin(tp)
    if dataclasses.is_dataclass(tp):
        if not isinstance(value, Mapping):
            raise ParamError(f"{key}: expected a mapping, got {value!r}")
        return from_mapping(tp, value, namespace=key)
    if origin in (typing.Union, types.UnionType):
        args = typing.get_args(tp)
        if value is None and type(None) in args:
            return None
        (inner,) = [a for a in args if a is not type(None)]
        return _convert(key, value, inner, meta)
    if origin in (list, tuple):
        if not isinstance(value, list | tuple):
            raise ParamError(f"{key}: expected a list, got {value!r}")
        (inner, *_) = typing.get_args(tp) or (Any,)
        items = [_convert(f"{key}[{i}]", v, inner, meta) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if tp is float:
        return _check_number(key, value, meta)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise ParamError(f"{key}: expected an integer, got {value!r}")
        _check_number(key, value, meta)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise ParamError(f"{key}: expected true or false, got {value!r}")
        return value
    if tp is str:
        if not isinstance(value, str):
            raise ParamError(f"{key}: expected a string, got {value!r}")
        return value
    return value


def from_mapping(
    cls: type[T], data: Mapping[str, Any], namespace: str = "", strict: bool = False
) -> T:
    """Build ``cls`` from ``data``; ``namespace`` prefixes key names in errors.

    strict: every field must be present (a node's YAML lists all its parameters); otherwise
    missing fields take their SI defaults.
    """
    if not isinstance(data, Mapping):
        raise ParamError(f"{namespace or '/'}: expected a mapping, got {data!r}")
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    prefix = namespace.rstrip("/") + "/" if namespace else ""
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ParamError(f"{prefix}{unknown[0]}: unknown parameter (known: {', '.join(fields)})")
    values = {}
    for name, f in fields.items():
        key = prefix + name
        if name not in data:
            has_default = (
                f.default is not dataclasses.MISSING or f.default_factory is not dataclasses.MISSING
            )
            if strict or not has_default:
                raise ParamError(f"{key}: missing parameter")
            continue
        values[name] = _convert(key, data[name], hints[name], f.metadata)
    try:
        return cls(**values)
    except (TypeError, ValueError) as e:
        if isinstance(e, ParamError):
            raise
        raise ParamError(f"{namespace or cls.__name__}: {e}") from e


def load_yaml(cls: type[T], path: str | Path, namespace: str = "", strict: bool = True) -> T:
    """Load ``cls`` from a YAML file; errors name the file and the key."""
    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except (OSError, yaml.YAMLError) as e:
        raise ParamError(f"{path}: cannot read parameters: {e}") from e
    try:
        return from_mapping(cls, data, namespace=namespace, strict=strict)
    except ParamError as e:
        raise ParamError(f"{e} (in {path})") from e
