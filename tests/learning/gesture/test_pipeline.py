"""The gesture pipeline end to end on a tiny synthetic corpus: autoencoder and GAN training (resumable, a
subprocess smoke run of the entry point), `ari-twin gesture` within ARI's limits, and the table."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest
import torch

from ari_twin.base.errors import ConfigError
from ari_twin.cli.main import main
from ari_twin.controllers.joint_trajectory import load_trajectory
from ari_twin.gesture_retarget.limit_check import check_trajectory
from ari_twin.learning.experiments.gesture_table import run as gesture_table
from ari_twin.learning.gesture.conversation import ConversingAri
from ari_twin.learning.gesture.corpus import CorpusConfig, generate_corpus
from ari_twin.learning.gesture.synthesis import GestureSynthesiser, captions, time_text
from ari_twin.learning.gesture.train_autoencoder import train_autoencoder
from ari_twin.learning.gesture.train_gan import NAMED_CONFIGS, load_generator, train_gan
from ari_twin.sim.world import WorldConfig
from tests.learning.gesture.synthetic_motion import synthetic_library

TINY = dataclasses.replace(
    NAMED_CONFIGS["gru-cpu"],
    generator_dim=8,
    discriminator_dim=4,
    batch=16,
    epochs=1,
    warmup_epochs=0,
    validate_every=4,
)


@pytest.fixture(scope="module")
def trained(tmp_path_factory):
    folder = tmp_path_factory.mktemp("gesture")
    library = synthetic_library()
    generate_corpus(
        folder / "corpus",
        library,
        CorpusConfig(speakers=3, fraction=0.001, talk_seconds=12.0, sentences=300, seed=1),
        progress=False,
    )
    train_autoencoder(folder / "corpus", folder / "ae.pt", epochs=1, batch=16)
    summary = train_gan(TINY, folder / "corpus", folder / "ae.pt", folder / "run", progress=False)
    return folder, library, summary


def test_training_keeps_the_best_by_validation_fgd_and_resumes(trained):
    folder, _, summary = trained
    per_epoch = summary["per_epoch"]
    assert summary["iterations"] == per_epoch and summary["history"]
    assert summary["best_val_fgd"] == pytest.approx(min(h["val_fgd"] for h in summary["history"]), abs=1e-4)
    more = train_gan(
        dataclasses.replace(TINY, epochs=2), folder / "corpus", folder / "ae.pt", folder / "run", progress=False
    )
    assert more["iterations"] == 2 * per_epoch and more["history"][: len(summary["history"])] == summary["history"]
    with pytest.raises(ConfigError, match="another configuration"):
        train_gan(
            dataclasses.replace(TINY, alpha=1.0), folder / "corpus", folder / "ae.pt", folder / "run", progress=False
        )
    generator, config, mean = load_generator(folder / "run" / "best.pt")
    assert config.generator_dim == 8 and mean.shape == (27,) and generator.style.speakers == 3


def test_a_new_run_can_start_from_a_saved_generator(trained, tmp_path):
    folder, _, _ = trained
    frozen = dataclasses.replace(TINY, lr_generator=0.0)  # Adam then leaves the generator as it started
    train_gan(frozen, folder / "corpus", folder / "ae.pt", tmp_path / "a", False, folder / "run" / "best.pt")
    start, _, _ = load_generator(folder / "run" / "best.pt")
    end, _, _ = load_generator(tmp_path / "a" / "best.pt")
    for (name, before), after in zip(start.state_dict().items(), end.state_dict().values(), strict=True):
        assert torch.equal(before, after), name
    assert json.loads((tmp_path / "a" / "config.json").read_text())["init_generator"] == str(folder / "run" / "best.pt")
    wider = dataclasses.replace(TINY, generator_dim=12)
    with pytest.raises(ConfigError, match="another architecture or size"):
        train_gan(wider, folder / "corpus", folder / "ae.pt", tmp_path / "b", False, folder / "run" / "best.pt")


def _conversation(folder, seconds: float) -> tuple[ConversingAri, list[float], list[str]]:
    """ARI conversing with two people for `seconds`: the world, the tracking errors while it gestured, and
    the captions while it spoke."""
    conversing = ConversingAri(
        WorldConfig(num_people=2, groups=0, seed=5), GestureSynthesiser(folder / "run" / "best.pt")
    )
    errors, shown = [], []
    while conversing.world.sim.time_s < seconds:
        conversing.step()
        follower = conversing.ari.player
        if follower is not None and not follower.done:
            names = conversing.world.sim.index.arm_head.names
            measured = conversing.world.sim.index.arm_head.positions(conversing.world.data)
            errors.append(float(np.abs(measured[follower.columns] - follower.reference()).max()))
            assert [names[c] for c in follower.columns] == list(follower.trajectory.joint_names)
        if conversing.world.crowd.robot_speaking:
            shown.append(conversing.caption())
    return conversing, errors, shown


def test_ari_converses_gesturing_its_lines_within_the_limits_and_deterministically(trained):
    folder, _, _ = trained
    conversing, errors, shown = _conversation(folder, 40.0)
    turns = conversing.turns
    assert len(turns) >= 2 and conversing.world.crowd.robot_turns == len(turns)
    assert all(t.violations == 0 and t.trajectory is not None for t in turns)
    assert all(t.text in conversing.sentences for t in turns)
    assert max(errors) < 0.05  # each gesture begins where ARI's joints are: no jump to follow
    assert shown and all(c.startswith("ARI: ") for c in shown)
    assert any(turns[0].words[-1].text in c for c in shown)  # the captions reach the line's last word
    again, _, _ = _conversation(folder, 40.0)
    assert [t.text for t in again.turns] == [t.text for t in turns]
    np.testing.assert_array_equal(again.turns[0].trajectory.q, turns[0].trajectory.q)
    conversing.reset(5)
    assert conversing.turns == [] and not conversing.world.crowd.robot_speaking and conversing.world.sim.time_s == 0


def test_the_training_entry_point_runs_in_a_subprocess(trained, tmp_path):
    folder, _, _ = trained
    command = [
        sys.executable,
        "-m",
        "ari_twin.learning.gesture.train_gan",
        "--config",
        "gru-cpu",
        "--corpus",
        str(folder / "corpus"),
    ]
    command += [
        "--autoencoder",
        str(folder / "ae.pt"),
        "--out",
        str(tmp_path / "run"),
        "--epochs",
        "1",
        "--batch",
        "64",
    ]
    done = subprocess.run(command, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "best validation FGD" in done.stdout and (tmp_path / "run" / "best.pt").is_file()


def test_gesture_command_is_deterministic_and_within_the_limits(trained, tmp_path, capsys):
    folder, _, _ = trained
    text = "hello, the lift is over there on the left, thank you"
    base = ["gesture", text, "--checkpoint", str(folder / "run" / "best.pt"), "--speaker", "2"]
    assert main([*base, "--out", str(tmp_path / "a.npz"), "--poses", str(tmp_path / "a.npy")]) == 0
    assert main([*base, "--out", str(tmp_path / "b.npz")]) == 0
    assert main([*base, "--out", str(tmp_path / "c.npz"), "--seed", "9", "--poses", str(tmp_path / "c.npy")]) == 0
    a, b = (load_trajectory(tmp_path / f"{k}.npz") for k in "ab")
    np.testing.assert_array_equal(a.q, b.q)
    assert not np.array_equal(np.load(tmp_path / "a.npy"), np.load(tmp_path / "c.npy"))  # another style draw
    assert check_trajectory(a) == [] and "within all limits" in capsys.readouterr().out
    poses = np.load(tmp_path / "a.npy")
    words = time_text(text)
    assert poses.shape == (4 + 30 * int(np.ceil(words[-1].end_s / 2.0)), 9, 3)
    spoken = (len(poses) - 1) / 15.0
    assert spoken <= a.duration_s <= spoken + 0.5  # from home one frame before, and settling on the last frame


@pytest.mark.parametrize(
    ("arguments", "message"),
    [(["   "], "the text to gesture is empty"), (["hello", "--speaker", "3"], "speaker 3 is not in 0..2")],
)
def test_gesture_command_refuses_bad_input(trained, tmp_path, capsys, arguments, message):
    folder, _, _ = trained
    status = main(
        ["gesture", *arguments, "--checkpoint", str(folder / "run" / "best.pt"), "--out", str(tmp_path / "x.npz")]
    )
    assert status == 2 and message in capsys.readouterr().err
    assert not (tmp_path / "x.npz").exists()


def test_captions_follow_the_words():
    words = time_text("one two three")
    lines = captions(words, 40)
    assert lines[0] == "" and lines[4] == "one" and lines[-1] == ""
    assert "one two three" in lines


def test_the_table_has_every_row_and_the_text_use_check(trained, tmp_path):
    folder, library, _ = trained
    rows = gesture_table(folder / "corpus", folder / "ae.pt", {"tiny": folder / "run" / "best.pt"}, library, tmp_path)
    names = [r["name"] for r in json.loads((tmp_path / "metrics.json").read_text())]
    assert (
        names
        == [r["name"] for r in rows]
        == [
            "tiny",
            "tiny (shuffled text)",
            "mean pose",
            "random training clip",
            "nearest neighbour (sentence embedding)",
            "grammar (upper bound)",
        ]
    )
    assert all(
        set(r) == {"name", "fgd", "fd", "maej"} and np.isfinite([r["fgd"], r["fd"], r["maej"]]).all() for r in rows
    )
    statistics = json.loads((tmp_path / "statistics.json").read_text())
    assert statistics["best_generator"] == "tiny" and set(statistics["text_use"]["tiny"]) == {
        "maej_matched_minus_shuffled",
        "fgd_matched_minus_shuffled",
    }
    assert "| grammar (upper bound) |" in (tmp_path / "table.md").read_text()
