"""Atomic outputs: a file appears only when complete; a failed write leaves nothing behind."""

from __future__ import annotations

import pytest

from ari_twin.base.atomic import atomic_output


def test_complete_write_replaces_the_target(tmp_path):
    target = tmp_path / "out.txt"
    target.write_text("old")
    with atomic_output(target) as tmp:
        assert tmp != target and tmp.suffix == ".txt"
        tmp.write_text("new")
        assert target.read_text() == "old"
    assert target.read_text() == "new"
    assert [p.name for p in tmp_path.iterdir()] == ["out.txt"]


def test_interrupted_write_leaves_no_file(tmp_path):
    target = tmp_path / "sub" / "out.txt"
    with pytest.raises(KeyboardInterrupt), atomic_output(target) as tmp:
        tmp.write_text("half")
        raise KeyboardInterrupt
    assert list((tmp_path / "sub").iterdir()) == []
