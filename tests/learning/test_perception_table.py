"""The perception table experiment on synthetic sequences: every row present, tests paired over sequences."""

from __future__ import annotations

import json

import pytest
import torch

from ari_twin.learning.experiments import perception_table
from ari_twin.perception.evaluate import SequenceRun
from ari_twin.perception.mot_data import read_sequence, sequence_folders
from ari_twin.perception.network import FairMOTNet, NetworkConfig
from ari_twin.perception.train import save_network
from tests.perception.synthetic_mot import write_dataset


def test_the_table_has_our_rows_the_references_and_paired_tests(tmp_path):
    root = write_dataset(tmp_path / "data", frames=3, splits=("test", "test"))
    torch.manual_seed(0)
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    weights = save_network(tmp_path / "net.pt", net)
    out = tmp_path / "out"
    perception_table.main(["--dataset", str(root), "--weights", str(weights), "--out", str(out)])
    report = json.loads((out / "metrics.json").read_text())
    assert report["sequences"] == 2 and report["frames"] == 6
    names = set(report["rows"])
    assert {"ours", "ours, IoU only", "ground-truth boxes + our tracker"} <= names
    tests = report["paired_over_sequences"]["HOTA"]
    assert "ours vs ground-truth boxes + our tracker" in tests
    assert all("p_holm" in t and t["n"] == 2 for t in tests.values())
    if report["notes"]:  # without the perception-baselines extra the references are said to be missing
        assert "references left out" in report["notes"][0]
    else:
        assert any(name.startswith("SSD-MobileNetV2") for name in names)
    assert (out / "table.md").read_text().startswith("| method | HOTA |")


def test_an_earlier_network_gets_a_row_and_its_keypoint_ap_is_paired_with_ours(tmp_path):
    root = write_dataset(tmp_path / "data", frames=3, splits=("test", "test"))
    torch.manual_seed(0)
    net = FairMOTNet(NetworkConfig(widths=(8, 8, 8, 8), blocks=(1, 1, 1, 1), fused=8, head=8, embedding=8))
    weights = save_network(tmp_path / "net.pt", net)
    earlier = save_network(tmp_path / "same.pt", net)  # the same network: every paired difference is zero
    out = tmp_path / "out"
    argv = ["--dataset", str(root), "--weights", str(weights), "--earlier-weights", str(earlier), "--out", str(out)]
    perception_table.main(argv)
    report = json.loads((out / "metrics.json").read_text())
    row = report["rows"]["ours, earlier network (same.pt)"]
    assert row["tracking"] == report["rows"]["ours"]["tracking"]
    paired = report["keypoint_ap_paired_with_earlier"]
    assert len(paired["ours"]) == 2 and paired["ours"] == paired["earlier"]
    assert paired["ours vs earlier"]["mean_difference"] == 0.0
    ranking = report["keypoint_ap_pose_vs_detection_score"]  # ours again, its poses ranked the old way
    assert ranking["ours"] == paired["ours"] and len(ranking["by detection score"]) == 2
    assert "ours vs ours, earlier network (same.pt)" in report["paired_over_sequences"]["IDF1"]


def test_single_person_frames_need_one_counted_person(tmp_path):
    root = write_dataset(tmp_path / "data", frames=2, people=1)
    sequence = read_sequence(sequence_folders(root, "test")[0])
    run = SequenceRun(sequence.name, 10.0, sequence.frames, [], [], 0.0)
    # one person, and that one is the "don't care" kind in the synthetic data (the last person is)
    assert perception_table.single_person_frames([run]) == []
    two = read_sequence(sequence_folders(write_dataset(tmp_path / "two", frames=2, people=2), "test")[0])
    counted_one = SequenceRun(two.name, 10.0, two.frames, [], [], 0.0)  # one counted, one don't-care
    assert perception_table.single_person_frames([counted_one]) == [(0, 0), (0, 1)]
    with pytest.raises(SystemExit):
        perception_table.main(["--help"])
