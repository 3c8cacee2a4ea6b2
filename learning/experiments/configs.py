"""Experiment configurations from JSON files: nested frozen dataclasses, validated field by field."""

from __future__ import annotations

import dataclasses
import json
import typing
from pathlib import Path
from typing import Any, TypeVar

T = TypeVar("T")


def from_dict(cls: type[T], data: dict[str, Any], where: str = "config") -> T:
    """Build dataclass `cls` from a mapping: nested dataclasses recurse, lists become tuples.

    Unknown keys raise ValueError naming them and the valid ones; missing keys keep their defaults.
    """
    if not isinstance(data, dict):
        raise ValueError(f"{where} must be a JSON object, got {type(data).__name__}")
    fields = {f.name: f for f in dataclasses.fields(cls)}  # type: ignore[arg-type]
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ValueError(f"{where}: unknown field(s) {unknown}; valid: {sorted(fields)}")
    hints = typing.get_type_hints(cls)
    values: dict[str, Any] = {}
    for name, value in data.items():
        kind = hints[name]
        if dataclasses.is_dataclass(kind):
            values[name] = from_dict(kind, value, f"{where}.{name}")  # type: ignore[arg-type]
        else:
            values[name] = tuple(value) if isinstance(value, list) else value
    return cls(**values)


def resolve_config(cls: type[T], path: Path | str | None, overrides: dict[str, Any]) -> T:
    """The config of a JSON file (or the defaults), with every override that is not None applied."""
    config = load_config(cls, path) if path else cls()
    return dataclasses.replace(config, **{k: v for k, v in overrides.items() if v is not None})  # type: ignore[type-var]


def load_config(cls: type[T], path: Path | str) -> T:
    """Read a JSON file (as written next to every run's results) into the dataclass `cls`."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ValueError(f"cannot read config {path}: {err}") from err
    return from_dict(cls, data, str(path))
