"""Standard JSON out: undefined numbers become null, nothing half-written."""

from __future__ import annotations

import json

import pytest

from ari_twin.base.jsonio import finite_or_null, write_json


def test_non_finite_numbers_become_null_at_any_depth():
    value = {"a": float("nan"), "b": [1.0, float("inf"), {"c": -float("inf")}], "d": (2, "x"), "e": 3}
    assert finite_or_null(value) == {"a": None, "b": [1.0, None, {"c": None}], "d": [2, "x"], "e": 3}


def test_write_json_is_standard_and_atomic(tmp_path):
    path = write_json(tmp_path / "out" / "r.json", {"time": float("nan"), "n": 1})
    assert json.loads(path.read_text()) == {"time": None, "n": 1}
    with pytest.raises(TypeError):
        write_json(tmp_path / "bad.json", {"x": object()})
    assert not (tmp_path / "bad.json").exists() and not list(tmp_path.glob(".bad*"))
