"""Reading MOTChallenge sequences, augmented crops, and a resumable training run (on synthetic data)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from ari_twin.base.checkpoint import CheckpointError, read_checkpoint, save_checkpoint
from ari_twin.base.errors import ConfigError
from ari_twin.perception.mot_data import (
    FLIP_PERMUTATION,
    TrainingCrops,
    augment,
    read_image,
    read_sequence,
    sequence_folders,
)
from ari_twin.perception.network import FairMOTNet, NetworkConfig
from ari_twin.perception.targets import LANDMARK_OFFSET_REACH, LANDMARK_RADIUS
from ari_twin.perception.train import TrainConfig, load_network, save_network, train
from ari_twin.sim.people.avatar import LANDMARK_NAMES
from tests.perception.synthetic_mot import write_dataset


@pytest.fixture(scope="module")
def synthetic(tmp_path_factory):
    return write_dataset(tmp_path_factory.mktemp("mot"))


def test_sequences_read_back_with_boxes_landmarks_and_dont_care_people(synthetic):
    (folder,) = sequence_folders(synthetic, "val")
    sequence = read_sequence(folder)
    assert sequence.size == (192, 128) and sequence.fps == 10 and len(sequence.frames) == 3
    frame = sequence.frames[1]
    assert frame.track_ids.tolist() == [1, 2, 3] and frame.counted.tolist() == [True, True, False]
    assert frame.landmarks.shape == (3, 18, 3) and (frame.landmarks[..., 2] == 2).all()
    inside = (frame.landmarks[..., 0] >= frame.boxes[:, None, 0]) & (frame.landmarks[..., 0] <= frame.boxes[:, None, 2])
    assert inside.all()
    with pytest.raises(ConfigError, match="no head sequences in split 'val'"):
        sequence_folders(synthetic, "val", camera="head")


def test_the_flip_swaps_left_and_right_landmarks_only():
    names = [LANDMARK_NAMES[j] for j in FLIP_PERMUTATION]
    assert names[0] == "nose" and names[1] == "neck" and names[2] == "left_shoulder" and names[5] == "right_shoulder"
    np.testing.assert_array_equal(FLIP_PERMUTATION[FLIP_PERMUTATION], np.arange(18))


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_augmented_landmarks_stay_inside_their_boxes(synthetic, seed):
    frame = read_sequence(sequence_folders(synthetic, "train")[0]).frames[0]
    image, boxes, marks = augment(
        read_image(frame.image), frame.boxes, frame.landmarks, (64, 96), frame.counted, np.random.default_rng(seed)
    )
    assert image.shape == (64, 96, 3) and image.dtype == np.uint8
    assert (boxes[:, 2] > boxes[:, 0]).all() and (boxes[:, 3] > boxes[:, 1]).all()
    tolerance = 1e-3
    assert (marks[..., 0] >= boxes[:, None, 0] - tolerance).all() and (
        marks[..., 0] <= boxes[:, None, 2] + tolerance
    ).all()
    assert (marks[..., 1] >= boxes[:, None, 1] - tolerance).all() and (
        marks[..., 1] <= boxes[:, None, 3] + tolerance
    ).all()


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 10_000))
def test_augmented_landmarks_stay_on_the_pixels_they_mark(seed):
    """A blob centred on a landmark (pixel i's centre at i) is still centred on it after scaling, cropping and
    flipping: within 0.1 px (a flip taken as x -> W - x would put it 1 px off)."""
    ys, xs = np.mgrid[0:96, 0:160]
    centre = (70.3, 41.6)
    blob = np.exp(-((xs - centre[0]) ** 2 + (ys - centre[1]) ** 2) / (2 * 2.5**2))
    image = np.repeat((200 * blob)[..., None], 3, axis=2).astype(np.uint8)
    marks = np.zeros((1, 18, 3), np.float32)
    marks[0, 0] = (*centre, 2)
    boxes = np.array([[60, 30, 80, 55]], np.float32)
    out, _, moved = augment(image, boxes, marks, (64, 128), np.array([True]), np.random.default_rng(seed))
    weight = out[..., 0].astype(float)
    weight[weight < 20] = 0  # the blob's core: its tails are cut by the crop's edge no more than symmetrically
    found = (np.mgrid[0:64, 0:128][::-1] * weight).sum(axis=(1, 2)) / weight.sum()
    np.testing.assert_allclose(found, moved[0, 0, :2], atol=0.1)


def test_crops_number_identities_over_sequences(synthetic):
    crops = TrainingCrops([read_sequence(f) for f in sequence_folders(synthetic, "train")], (64, 96))
    assert crops.identities == 6 and len(crops) == 6
    image, targets = crops[0]
    assert image.shape == (3, 64, 96) and image.min() >= 0 and image.max() <= 1
    assert targets["heatmap"].shape == (1, 16, 24)


SMALL_RUN = dict(crop=(64, 96), batch=2, checkpoint_every=1, validate_every=2, threads=1, embedding=16)


def test_a_run_checkpoints_resumes_and_refuses_another_configuration(synthetic, tmp_path):
    out = tmp_path / "run"
    config = TrainConfig(dataset=str(synthetic), steps=2, **SMALL_RUN)
    first = train(config, out, progress=False)
    assert [h["step"] for h in first["history"]] == [2] and (out / "best.pt").is_file()
    longer = train(TrainConfig(dataset=str(synthetic), steps=3, **SMALL_RUN), out, progress=False)
    assert [h["step"] for h in longer["history"]] == [2, 3]  # continued from step 2
    assert json.loads((out / "config.json").read_text())["steps"] == 3
    with pytest.raises(ConfigError, match="another configuration"):
        train(TrainConfig(dataset=str(synthetic), steps=3, seed=1, **SMALL_RUN), out, progress=False)


def test_fine_tuning_starts_from_the_given_network_and_refuses_another_encoder(synthetic, tmp_path):
    first = tmp_path / "first"
    train(TrainConfig(dataset=str(synthetic), steps=2, seed=1, **SMALL_RUN), first, progress=False)  # another init
    start = load_network(first / "best.pt").state_dict()
    tiny = {**SMALL_RUN, "warmup_steps": 1}
    config = TrainConfig(
        dataset=str(synthetic), steps=1, learning_rate=1e-9, initial_weights=str(first / "best.pt"), **tiny
    )
    train(config, tmp_path / "tuned", progress=False)
    tuned = load_network(tmp_path / "tuned" / "best.pt").state_dict()
    scratch = train(TrainConfig(dataset=str(synthetic), steps=1, learning_rate=1e-9, **tiny), tmp_path / "new", False)
    assert scratch["history"]
    fresh = load_network(tmp_path / "new" / "best.pt").state_dict()
    weights = [k for k, v in start.items() if v.is_floating_point() and "running" not in k]
    assert all(torch.allclose(tuned[k], start[k], atol=1e-3) for k in weights)
    assert not all(torch.allclose(fresh[k], start[k], atol=1e-3) for k in weights)
    with pytest.raises(ConfigError, match="does not have the encoder of a 'resnet18' network"):
        train(
            TrainConfig(dataset=str(synthetic), network="resnet18", initial_weights=str(first / "best.pt")),
            tmp_path / "x",
            False,
        )


def test_fine_tuning_into_a_wider_pose_trunk_keeps_the_encoder_and_starts_the_pose_layers_afresh(synthetic, tmp_path):
    first = tmp_path / "first"
    train(TrainConfig(dataset=str(synthetic), steps=2, seed=1, **SMALL_RUN), first, progress=False)
    start = load_network(first / "best.pt").state_dict()
    tiny = {**SMALL_RUN, "warmup_steps": 1}
    config = TrainConfig(
        dataset=str(synthetic),
        network="light-pose",
        steps=1,
        learning_rate=1e-9,
        initial_weights=str(first / "best.pt"),
        **tiny,
    )
    summary = train(config, tmp_path / "tuned", progress=False)
    tuned = load_network(tmp_path / "tuned" / "best.pt")
    assert tuned.config.pose_layers == 2 and tuned.config.offset_per_landmark
    weights = tuned.state_dict()
    encoder = ("stem", "stages", "fusion", "trunks.detection", "heads.box")
    kept = [k for k, v in start.items() if k.startswith(encoder) and v.is_floating_point() and "running" not in k]
    assert kept and all(torch.allclose(weights[k], start[k], atol=1e-3) for k in kept)
    assert summary["fresh_from_initial_weights"] == [
        "heads.joints",
        "heads.landmark_offset",
        "heads.landmarks",
        "trunks.pose.0",
        "trunks.pose.2",
    ]
    assert summary["landmark_offset_reach"] == LANDMARK_OFFSET_REACH  # light-pose: an offset per landmark
    assert summary["config"]["landmark_radius"] == LANDMARK_RADIUS


def test_a_network_saved_before_the_pose_trunk_options_loads_with_their_earlier_values(tmp_path):
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    path = save_network(tmp_path / "net.pt", net)
    state = read_checkpoint(path)
    for option in ("pose_head", "pose_layers", "offset_per_landmark"):
        del state["config"][option]
    save_checkpoint(path, state.pop("kind"), state.pop("shape")[:-3], state)  # as the first checkpoints were
    loaded = load_network(path)
    assert (loaded.config.pose_head, loaded.config.pose_layers, loaded.config.offset_per_landmark) == (32, 1, False)


def test_a_saved_network_loads_with_the_same_outputs_to_float16_precision(tmp_path):
    torch.manual_seed(0)
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8)).eval()
    path = save_network(tmp_path / "net.pt", net)
    loaded = load_network(path)
    image = torch.rand(1, 3, 64, 64)
    with torch.no_grad():
        a, b = net(image), loaded(image)
    for name in a:
        torch.testing.assert_close(a[name], b[name], atol=2e-2, rtol=2e-2)
    path.write_bytes(path.read_bytes()[:-20])
    with pytest.raises(CheckpointError):
        load_network(path)


def test_the_offset_reach_follows_the_offset_map_unless_set(synthetic):
    assert TrainConfig(dataset=str(synthetic)).offset_reach() == 0  # light: one shared offset map
    assert TrainConfig(dataset=str(synthetic), network="light-pose").offset_reach() == LANDMARK_OFFSET_REACH
    assert TrainConfig(dataset=str(synthetic), network="light-pose", landmark_offset_reach=0).offset_reach() == 0


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"network": "vgg"}, "unknown network 'vgg'"),
        ({"crop": (60, 96)}, "multiples of 32"),
        ({"batch": 0}, "batch must be >= 1"),
        ({"device": "cuda:7"}, "not available here"),
        ({"landmark_offset_reach": 2}, "needs a network with an offset per landmark"),
        ({"network": "light-pose", "landmark_offset_reach": 9}, "must be 0..8 cells"),
        ({"landmark_radius": -1}, "landmark_radius must be 0..32 cells or None"),
        ({"landmark_offset_weights": "cosine"}, "unknown landmark_offset_weights 'cosine'; valid: gaussian, uniform"),
    ],
)
def test_bad_training_configs_are_refused(change, message, synthetic):
    with pytest.raises(ConfigError, match=message):
        TrainConfig(dataset=str(synthetic), **change).validate()
