"""The bad-input table (docs/bad_inputs.md), row by row: exit status 2, one line on stderr naming the
problem, no traceback, no file left behind or changed. Also: SIGTERM leaves no partial video."""

from __future__ import annotations

import io
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import torch

from ari_twin.base.checkpoint import save_checkpoint
from ari_twin.cli.main import main
from ari_twin.learning.rl.pearl import PEARL, PEARLConfig

ROOT = Path(__file__).resolve().parents[2]
TABLE = ROOT / "docs" / "bad_inputs.md"
ROW = re.compile(r"^\| `(?P<command>[^`]+)` \| `(?P<message>[^`]+)` \|$")


def table_rows() -> list[tuple[str, str]]:
    rows = [ROW.match(line) for line in TABLE.read_text().splitlines()]
    return [(m["command"], m["message"]) for m in rows if m]


def _npz(path: Path, **arrays: np.ndarray) -> None:
    with path.open("wb") as f:
        np.savez(f, **arrays)


def make_inputs(folder: Path) -> dict[str, Path]:
    """Every `{name}` file of the table, made in `folder`."""
    inputs = {name: folder / name for name in ("directory.mp4", "file", "used_folder", "missing.yaml")}
    inputs["directory.mp4"].mkdir()
    inputs["file"].write_text("a file")
    inputs["used_folder"].mkdir()
    (inputs["used_folder"] / "gt.txt").write_text("an earlier run")

    def add(name: str) -> Path:
        inputs[name] = folder / name
        return inputs[name]

    add("latin1.yaml").write_bytes("play_motion:\n  motions:\n    w\xe4ve: {}\n".encode("latin-1"))
    add("garbage.npz").write_bytes(np.random.default_rng(0).bytes(300))
    good = io.BytesIO()
    np.savez(good, joint_names=np.array(["arm_left_1_joint"]), t=np.arange(3.0), q=np.zeros((3, 1)))
    add("truncated.npz").write_bytes(good.getvalue()[: len(good.getvalue()) // 2])
    add("empty.npz").write_bytes(b"")
    _npz(add("strings.npz"), joint_names=np.array(["arm_left_1_joint"]), t=np.arange(2.0), q=np.array([["a"], ["b"]]))
    _npz(add("scalar_names.npz"), joint_names=np.array(5), t=np.arange(2.0), q=np.zeros((2, 1)))
    names = np.array(["arm_left_1_joint", "arm_left_1_joint"])
    _npz(add("duplicate_joints.npz"), joint_names=names, t=np.arange(2.0), q=np.zeros((2, 2)))
    add("long_motion.yaml").write_text(
        "play_motion:\n  motions:\n    slow:\n      joints: [head_1_joint]\n      points:\n"
        "        - {time_from_start: 0.0, positions: [0.0]}\n"
        "        - {time_from_start: 1.0e9, positions: [0.1]}\n"
    )
    upright = np.zeros((3, 9, 3))
    upright[..., 1] = -1.0
    _npz(add("fps0.npz"), poses=upright, fps=np.array(0.0))
    _npz(add("poses.npz"), poses=upright, fps=np.array(15.0))
    add("strings.json").write_text('{"frames": [["a"]]}')
    add("garbage.bvh").write_text("hello\n")
    add("garbage.mp4").write_bytes(np.random.default_rng(1).bytes(500))
    add("unknown_skeleton.bvh").write_text(
        "HIERARCHY\nROOT a\n{\n OFFSET 0 0 0\n CHANNELS 3 Xrotation Yrotation Zrotation\n}\n"
        "MOTION\nFrames: 1\nFrame Time: 0.1\n0 0 0\n"
    )
    policy = PEARL(996, 2, PEARLConfig(latent=3, conditioning="rbf", hidden=(8,), encoder_hidden=(8,)))
    policy.save_policy(add("policy.pt"), {"env": "gaze", "family": "convex", "experiment": "gaze-convex"})
    wrapper = torch.load(inputs["policy.pt"], weights_only=True)
    wrapper["payload"][len(wrapper["payload"]) // 2] ^= 1  # one bit flipped, the hash kept
    torch.save(wrapper, add("flipped.pt"))
    save_checkpoint(add("huge_shape.pt"), "PEARL-policy", [10**6, 2, 3, 9], {})
    return inputs


def _fill(text: str, values: dict[str, str]) -> str:
    """`text` with every {name} replaced by values[name]."""
    return re.sub(r"\{([^{}]+)\}", lambda m: values[m[1]], text)


def _snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    return {str(p.relative_to(folder)): (p.stat().st_size, p.stat().st_mtime_ns) for p in folder.rglob("*")}


@pytest.fixture(scope="module")
def inputs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, Path]]:
    folder = tmp_path_factory.mktemp("bad_inputs")
    return folder, make_inputs(folder)


def test_the_table_has_its_rows():
    assert len(table_rows()) >= 40


@pytest.mark.parametrize(("command", "message"), table_rows(), ids=[c for c, _ in table_rows()])
def test_bad_input_row(command, message, inputs, tmp_path, capsys):
    folder, files = inputs
    values = {"tmp": str(tmp_path), **{name: str(path) for name, path in files.items()}}
    argv = [_fill(word, values) for word in command.split()]
    before, before_inputs = _snapshot(tmp_path), _snapshot(folder)
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1, err
    assert _fill(message, values) in lines[0] and "Traceback" not in err
    assert _snapshot(tmp_path) == before and _snapshot(folder) == before_inputs


def test_sigterm_leaves_no_partial_video(tmp_path):
    out = tmp_path / "v.mp4"
    command = [sys.executable, "-m", "ari_twin.cli.main", "render", "--out", str(out), "--seconds", "60"]
    process = subprocess.Popen(command, cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60
    while not any(tmp_path.glob(".v.partial-*")) and time.monotonic() < deadline and process.poll() is None:
        time.sleep(0.2)  # wait until the video is being written
    process.send_signal(signal.SIGTERM)
    _, err = process.communicate(timeout=60)
    assert process.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []
