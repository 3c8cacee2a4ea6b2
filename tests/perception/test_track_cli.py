"""`ari-twin track` and `ari-twin eval-perception` end to end on a small synthetic video and dataset."""

from __future__ import annotations

import json

import numpy as np
import torch

from ari_twin.cli.main import main
from ari_twin.perception.inference import DEFAULT_WEIGHTS, HEAD_CAMERA_WEIGHTS, Perceiver
from ari_twin.perception.mot_data import read_image, read_sequence, sequence_folders
from ari_twin.perception.network import PRESETS, FairMOTNet, NetworkConfig
from ari_twin.perception.train import load_network, save_network
from ari_twin.sim.video import write_video
from tests.perception.synthetic_mot import write_dataset


def _tiny_weights(path):
    torch.manual_seed(0)
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    return save_network(path, net)


def test_track_writes_motchallenge_rows_keypoints_and_a_video(tmp_path):
    root = write_dataset(tmp_path / "data", frames=5)
    frames = [read_image(f.image) for f in read_sequence(sequence_folders(root, "test")[0]).frames]
    video = write_video(tmp_path / "in.mp4", len(frames), lambda i: frames[i], 10.0)
    weights = _tiny_weights(tmp_path / "net.pt")
    out, kp, annotated = tmp_path / "tracks.txt", tmp_path / "kp.json", tmp_path / "annotated.mp4"
    args = ["track", str(video), "--out", str(out), "--keypoints", str(kp), "--video", str(annotated)]
    assert main([*args, "--weights", str(weights), "--threshold", "0.05"]) == 0
    rows = np.loadtxt(out, delimiter=",", ndmin=2)
    assert rows.shape[1] == 10 and set(rows[:, 0]) <= {1, 2, 3, 4, 5} and (rows[:, 1] >= 1).all()
    assert (rows[:, 7:] == -1).all() and (rows[:, 4] > 0).all()
    records = json.loads(kp.read_text())
    assert len(records) == len(rows) and all(len(r["keypoints"]) == 54 for r in records)
    assert annotated.stat().st_size > 0


def test_eval_perception_writes_its_report(tmp_path, capsys):
    root = write_dataset(tmp_path / "data")
    report = tmp_path / "report.json"
    weights = _tiny_weights(tmp_path / "net.pt")
    assert main(["eval-perception", str(root), "--weights", str(weights), "--out", str(report)]) == 0
    assert json.loads(report.read_text())["frames"] == 3
    assert "ground-truth boxes + our tracker" in capsys.readouterr().out


def test_the_committed_network_loads_and_finds_nobody_in_an_empty_room():
    assert DEFAULT_WEIGHTS.stat().st_size < 4_000_000  # a few MB at most
    perceiver = Perceiver.load()
    wall = np.full((448, 800, 3), 200, np.uint8)
    found = perceiver.detect(wall)
    assert len(found) == 0 and found.embeddings.shape == (0, 128)


def test_the_committed_networks_are_the_light_pose_one_and_the_first_light_one_it_was_tuned_from():
    assert load_network(DEFAULT_WEIGHTS).config == PRESETS["light-pose"]
    first = load_network(DEFAULT_WEIGHTS.with_name("fairmot_light.pt"))  # written before the pose-trunk options
    assert first.config == PRESETS["light"] and load_network(HEAD_CAMERA_WEIGHTS).config == PRESETS["light"]
