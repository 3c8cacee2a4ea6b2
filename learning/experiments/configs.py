"""Experiment configurations from JSON files: nested frozen dataclasses, validated field by field, each
field documented by the string written under it (an attribute docstring, as Sphinx reads them)."""

from __future__ import annotations

import ast
import dataclasses
import inspect
import json
import textwrap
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
    """The config of a JSON file (or the defaults), with every override that is not None applied; keys are
    field names, dotted for nested configs ("meta.iterations")."""
    config = load_config(cls, path) if path else cls()
    return with_overrides(config, {k: v for k, v in overrides.items() if v is not None})


def with_overrides(config: T, overrides: dict[str, Any]) -> T:
    """A copy of dataclass `config` with fields replaced; dotted keys reach into nested configs."""
    top: dict[str, Any] = {}
    nested: dict[str, dict[str, Any]] = {}
    for key, value in overrides.items():
        head, _, rest = key.partition(".")
        if rest:
            nested.setdefault(head, {})[rest] = value
        else:
            top[head] = value
    for head, inner in nested.items():
        top[head] = with_overrides(getattr(config, head), inner)
    return dataclasses.replace(config, **top)  # type: ignore[type-var]


def load_config(cls: type[T], path: Path | str) -> T:
    """Read a JSON file (as written next to every run's results) into the dataclass `cls`."""
    path = Path(path)
    try:
        data = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as err:
        raise ValueError(f"cannot read config {path}: {err}") from err
    return from_dict(cls, data, str(path))


def field_docs(cls: type) -> dict[str, str]:
    """{field: docstring} of a dataclass and the dataclasses it derives from, read from the string literal
    under each annotated field."""
    docs: dict[str, str] = {}
    for klass in reversed(cls.__mro__):
        if dataclasses.is_dataclass(klass):
            docs.update(_own_field_docs(klass))
    return docs


def _own_field_docs(cls: type) -> dict[str, str]:
    """{field: docstring} of the fields written in `cls`'s own body."""
    body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0]
    if not isinstance(body, ast.ClassDef):
        raise TypeError(f"{cls!r} is not a class")
    docs = {}
    for node, following in zip(body.body, body.body[1:]):
        if (
            isinstance(node, ast.AnnAssign)
            and isinstance(node.target, ast.Name)
            and isinstance(following, ast.Expr)
            and isinstance(following.value, ast.Constant)
            and isinstance(following.value.value, str)
        ):
            docs[node.target.id] = inspect.cleandoc(following.value.value)
    return docs
