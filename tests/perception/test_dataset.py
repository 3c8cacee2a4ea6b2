"""Dataset rendering: MOTChallenge and COCO files that agree, resuming, refusing other settings, no half
sequences, the same files from one process or two."""

from __future__ import annotations

import configparser
import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

from ari_twin.base.errors import ConfigError
from ari_twin.perception import dataset as dataset_module
from ari_twin.perception.dataset import DatasetRequest, generate_dataset
from ari_twin.perception.sensor_effects import decode_jpeg

# Sequence 0 (reception, 7 people) is a test sequence, sequence 3 a training one.
SMALL = DatasetRequest(sequences=1, seconds=0.3, seed=0, fps=10, cameras=("fisheye", "head"))


@pytest.fixture(scope="module")
def small(tmp_path_factory) -> tuple[Path, dict]:
    out = tmp_path_factory.mktemp("dataset")
    return out, generate_dataset(SMALL, out, progress=False)


def test_each_camera_gets_a_motchallenge_sequence_whose_files_agree(small):
    out, manifest = small
    assert [r["name"] for r in manifest["sequences"]] == ["ari-0000-reception-fisheye", "ari-0000-reception-head"]
    assert manifest["last_run"]["frames"] == 6
    for record, width in zip(manifest["sequences"], (800, 597)):
        folder = out / "test" / record["name"]
        info = configparser.ConfigParser()
        info.read(folder / "seqinfo.ini")
        sequence = info["Sequence"]
        assert (sequence["imDir"], sequence["seqLength"], sequence["imWidth"], sequence["imHeight"]) == (
            "img1",
            "3",
            str(width),
            "448",
        )
        images = sorted((folder / "img1").iterdir())
        assert [p.name for p in images] == ["000001.jpg", "000002.jpg", "000003.jpg"]
        assert decode_jpeg(images[0].read_bytes()).shape == (448, width, 3)
        rows = np.loadtxt(folder / "gt" / "gt.txt", delimiter=",", ndmin=2)
        coco = json.loads((folder / "keypoints.json").read_text())
        assert [im["file_name"] for im in coco["images"]] == [f"img1/{f:06d}.jpg" for f in (1, 2, 3)]
        mot_ids = {(int(r[0]), int(r[1])) for r in rows if r[8] > 0}  # visible people: in both files
        coco_ids = {(a["image_id"], a["track_id"]) for a in coco["annotations"]}
        assert mot_ids == coco_ids
        assert set(rows[:, 1].astype(int)) <= set(range(1, record["people"] + 1))
    assert (out / "test" / manifest["sequences"][0]["name"] / "gt" / "gt.txt").read_text().count("\n") >= 3


def test_a_rerun_resumes_and_other_settings_are_refused_before_any_work(small, monkeypatch):
    out, _ = small
    monkeypatch.setattr(dataset_module, "render_job", _must_not_render)
    again = generate_dataset(SMALL, out, progress=False)
    assert again["last_run"]["frames"] == 0 and len(again["sequences"]) == 2
    with pytest.raises(ConfigError, match=r"other settings \(fps, seconds\)"):
        generate_dataset(DatasetRequest(**{**SMALL.__dict__, "seconds": 1.0, "fps": 5}), out, progress=False)


def _must_not_render(job):
    raise AssertionError("a finished sequence was rendered again")


def test_an_interrupted_world_leaves_no_sequence_and_no_staging(tmp_path, monkeypatch):
    calls = []

    def failing_encoder(image, quality):
        calls.append(1)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return b"jpeg"

    monkeypatch.setattr(dataset_module, "encode_jpeg", failing_encoder)
    with pytest.raises(KeyboardInterrupt):
        generate_dataset(SMALL, tmp_path, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["settings.json"]


def test_a_folder_with_other_files_is_refused(tmp_path):
    (tmp_path / "notes.txt").write_text("mine")
    with pytest.raises(ConfigError, match=r"holds other files and no settings\.json"):
        generate_dataset(SMALL, tmp_path, progress=False)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["notes.txt"]


def test_two_workers_write_the_same_ground_truth_as_one(tmp_path):
    request = DatasetRequest(sequences=4, seconds=0.2, seed=3, fps=10)
    one = generate_dataset(request, tmp_path / "one", progress=False)
    two = generate_dataset(request, tmp_path / "two", workers=2, progress=False)
    assert one["sequences"] == two["sequences"]
    splits = {r["split"] for r in one["sequences"]}
    assert splits == {"train", "test"}
    for record in one["sequences"]:
        relative = Path(record["split"]) / record["name"]
        for name in ("gt/gt.txt", "keypoints.json", "sequence.json"):
            assert (tmp_path / "one" / relative / name).read_bytes() == (
                tmp_path / "two" / relative / name
            ).read_bytes()


@pytest.mark.skipif(importlib.util.find_spec("ray") is None, reason="the cluster extra (ray) is not installed")
def test_ray_tasks_write_the_same_ground_truth_as_one_process(tmp_path):
    import ray

    request = DatasetRequest(sequences=2, seconds=0.2, seed=3, fps=10)
    one = generate_dataset(request, tmp_path / "one", progress=False)
    try:
        on_ray = generate_dataset(request, tmp_path / "ray", ray_address="local", progress=False)
    finally:
        ray.shutdown()
    assert on_ray["sequences"] == one["sequences"] and on_ray["last_run"]["workers"] == "ray"
    for record in one["sequences"]:
        relative = Path(record["split"]) / record["name"] / "gt" / "gt.txt"
        assert (tmp_path / "one" / relative).read_bytes() == (tmp_path / "ray" / relative).read_bytes()
