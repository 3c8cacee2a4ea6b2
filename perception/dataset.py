"""Rendering a perception dataset: randomised twin worlds seen by ARI's cameras, with exact ground truth.

Layout (MOTChallenge, so standard tools read it; COCO keypoints beside):

    OUT/settings.json                     what was asked (a rerun with the same settings resumes)
    OUT/dataset.json                      every sequence: split, scenario, world seed, camera, frames, people
    OUT/{train,val,test}/NAME/seqinfo.ini
                         NAME/img1/000001.jpg ...
                         NAME/gt/gt.txt   frame, id, left, top, width, height, 1, 1, visibility (full boxes)
                         NAME/keypoints.json   COCO: visible boxes, 18 landmarks with flags, track ids
                         NAME/sequence.json    the sequence's plan: world, head schedule, sensor effects

Each world is simulated once and rendered by every camera asked for; a sequence folder appears whole
(written aside, then renamed) or not at all. Worlds render in worker processes (`workers`) or as Ray
tasks on a cluster whose nodes share OUT's file system.
"""

from __future__ import annotations

import dataclasses
import json
import multiprocessing
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
from tqdm import tqdm

from ari_twin.base.errors import ConfigError
from ari_twin.base.jsonio import write_json
from ari_twin.controllers.ari import AriController
from ari_twin.perception.dataset_plan import CAMERAS, MAX_PEOPLE, SequencePlan, check_people_range, plan_sequence
from ari_twin.perception.sensor_effects import apply_blur_and_noise, encode_jpeg
from ari_twin.sim.ground_truth import PeopleIndex, SequenceRecorder, people_truth
from ari_twin.sim.world import World, ari_camera

IMAGE_DIR = "img1"
IMAGE_PATTERN = IMAGE_DIR + "/{frame:06d}.jpg"


@dataclass(frozen=True, kw_only=True)
class DatasetRequest:
    """A dataset to render: sequences (worlds), seconds each, dataset seed, frame rate [Hz], cameras, the range of
    people per world (lowest, highest)."""

    sequences: int
    seconds: float
    seed: int
    fps: float = 15.0
    cameras: tuple[str, ...] = ("fisheye",)
    quality: str = "fast"
    people: tuple[int, int] = (0, MAX_PEOPLE)

    def validate(self) -> None:
        """Raise ConfigError naming the bad value."""
        if self.sequences < 1:
            raise ConfigError(f"sequences must be >= 1, got {self.sequences}")
        if not self.seconds > 0 or not 0 < self.fps <= 30:
            raise ConfigError(f"seconds must be > 0 and fps in (0, 30], got {self.seconds} s at {self.fps} fps")
        bad = [c for c in self.cameras if c not in CAMERAS]
        if bad or not self.cameras or len(set(self.cameras)) != len(self.cameras):
            raise ConfigError(f"cameras must be distinct names from {', '.join(CAMERAS)}, got {list(self.cameras)}")
        if self.quality not in ("fast", "full"):
            raise ConfigError(f"quality must be fast or full, got '{self.quality}'")
        check_people_range(self.people)

    @property
    def frames(self) -> int:
        """Frames per sequence."""
        return max(1, round(self.seconds * self.fps))


@dataclass(frozen=True)
class Job:
    """One world to render into `out` (picklable, for worker processes and Ray)."""

    plan: SequencePlan
    request: DatasetRequest
    out: Path


def sequence_dirs(out: Path, plan: SequencePlan, cameras: Iterable[str]) -> list[Path]:
    """The folders a plan's sequences occupy, one per camera."""
    return [out / plan.split / plan.name(camera) for camera in cameras]


def render_job(job: Job) -> int:
    """Simulate the job's world and write one MOTChallenge sequence per camera; returns frames rendered."""
    plan, request = job.plan, job.request
    world = World(plan.world)
    ari = AriController(world.sim)
    index = PeopleIndex.build(world.model, len(world.looks))
    cameras = {name: ari_camera(world.model, name, request.quality) for name in request.cameras}
    staging = Path(tempfile.mkdtemp(prefix=f".ari-{plan.index:04d}-", dir=job.out))
    noise = np.random.default_rng(plan.effects_seed)
    try:
        recorders = {
            name: SequenceRecorder(plan.name(name), cam.width, cam.height, IMAGE_PATTERN)
            for name, cam in cameras.items()
        }
        head = list(plan.head)
        for frame in range(1, request.frames + 1):
            t = (frame - 1) / request.fps
            while head and head[0].t_s <= t + 1e-9:
                target = head.pop(0)
                ari.head.look(target.pan_rad, target.tilt_rad)
            while world.sim.time_s < t - 1e-9:
                ari.step()
            for name, cam in cameras.items():
                rendered = cam.render_frames(world.data, depth=True, segmentation=True)
                recorders[name].add(people_truth(world.model, world.data, cam, rendered, index, world.crowd.speaking))
                image = apply_blur_and_noise(rendered.rgb, plan.effects, noise)
                path = staging / plan.name(name) / IMAGE_PATTERN.format(frame=frame)
                path.parent.mkdir(parents=True, exist_ok=True)
                path.write_bytes(encode_jpeg(image, plan.effects.jpeg_quality))
        for name, recorder in recorders.items():
            _finish_sequence(staging, recorder, plan, name, request)
        for name in cameras:
            final = job.out / plan.split / plan.name(name)
            final.parent.mkdir(parents=True, exist_ok=True)
            if final.exists():
                shutil.rmtree(final)
            (staging / plan.name(name)).rename(final)
    finally:
        for cam in cameras.values():
            cam.close()
        shutil.rmtree(staging, ignore_errors=True)
    return request.frames * len(cameras)


def _finish_sequence(
    staging: Path, recorder: SequenceRecorder, plan: SequencePlan, camera: str, request: DatasetRequest
) -> None:
    folder = staging / recorder.camera_name
    recorder.write(staging)
    (folder / "seqinfo.ini").write_text(
        "[Sequence]\n"
        f"name={recorder.camera_name}\nimDir={IMAGE_DIR}\nframeRate={request.fps:g}\nseqLength={request.frames}\n"
        f"imWidth={recorder.width}\nimHeight={recorder.height}\nimExt=.jpg\n"
    )
    write_json(folder / "sequence.json", sequence_record(plan, camera, request))


def sequence_record(plan: SequencePlan, camera: str, request: DatasetRequest) -> dict:
    """What dataset.json says of one sequence (and its sequence.json, with the full plan)."""
    return {
        "name": plan.name(camera),
        "split": plan.split,
        "index": plan.index,
        "camera": camera,
        "scenario": plan.world.scenario,
        "world_seed": plan.world.seed,
        "people": plan.world.num_people,
        "frames": request.frames,
        "fps": request.fps,
        "plan": dataclasses.asdict(plan),
    }


def generate_dataset(
    request: DatasetRequest,
    out: Path,
    *,
    workers: int = 1,
    ray_address: str | None = None,
    progress: bool = True,
) -> dict:
    """Render every sequence of `request` not yet in `out` and write dataset.json; returns its contents.

    Raises ConfigError, before any rendering, when `out` holds a dataset made with other settings."""
    request.validate()
    if workers < 1:
        raise ConfigError(f"workers must be >= 1, got {workers}")
    ray = _connect_ray(ray_address) if ray_address is not None else None
    out.mkdir(parents=True, exist_ok=True)
    _claim(out, request)
    for leftover in out.glob(".ari-*"):  # staging folders of an interrupted run
        shutil.rmtree(leftover, ignore_errors=True)
    plans = [plan_sequence(request.seed, k, request.seconds, request.people) for k in range(request.sequences)]
    seeds = [p.world.seed for p in plans]
    if len(set(seeds)) != len(seeds):
        raise ConfigError(f"dataset seed {request.seed} draws the same world seed twice; choose another seed")
    todo = [Job(p, request, out) for p in plans if not all(d.is_dir() for d in sequence_dirs(out, p, request.cameras))]
    start = time.perf_counter()
    frames = 0
    bar = tqdm(total=len(todo) * request.frames * len(request.cameras), unit="frame", disable=not progress)
    with bar:
        for rendered in _run(todo, workers, ray):
            frames += rendered
            bar.update(rendered)
    wall = time.perf_counter() - start
    manifest = {
        "settings": _settings(request),
        "sequences": [_read_record(out, p, c) for p in plans for c in request.cameras],
        "last_run": {
            "frames": frames,
            "wall_s": round(wall, 2),
            "frames_per_s": round(frames / wall, 2) if frames else None,
            "workers": "ray" if ray_address else workers,
        },
    }
    write_json(out / "dataset.json", manifest)
    return manifest


def _settings(request: DatasetRequest) -> dict:
    settings = {**dataclasses.asdict(request), "cameras": list(request.cameras), "people": list(request.people)}
    if request.people == (0, MAX_PEOPLE):
        del settings["people"]  # the default: datasets made before the option existed resume as they were
    return settings


def _claim(out: Path, request: DatasetRequest) -> None:
    """Write settings.json, or check that the one there matches (resuming); ConfigError if it does not."""
    path = out / "settings.json"
    settings = _settings(request)
    if path.exists():
        existing = json.loads(path.read_text())
        if existing != settings:
            changed = sorted(k for k in settings if existing.get(k) != settings[k])
            changes = ", ".join(changed)
            raise ConfigError(f"{out} holds a dataset made with other settings ({changes}); use another folder")
        return
    if any(out.iterdir()):
        raise ConfigError(f"{out} holds other files and no settings.json; use a new or empty folder")
    write_json(path, settings)


def _read_record(out: Path, plan: SequencePlan, camera: str) -> dict:
    record = json.loads((out / plan.split / plan.name(camera) / "sequence.json").read_text())
    record.pop("plan")
    return record


def _run(jobs: list[Job], workers: int, ray: ModuleType | None) -> Iterator[int]:
    """Frames rendered by each job as it finishes: on a Ray cluster, in this process, or a process pool."""
    if ray is not None:
        task: Callable = ray.remote(render_job).remote
        pending = [task(job) for job in jobs]
        while pending:
            done, pending = ray.wait(pending, num_returns=1)
            yield int(ray.get(done[0]))
    elif workers == 1 or len(jobs) <= 1:
        yield from map(render_job, jobs)
    else:
        with multiprocessing.get_context("spawn").Pool(workers, initializer=_worker_setup) as pool:
            yield from pool.imap_unordered(render_job, jobs)


def _worker_setup() -> None:
    """One render thread and one OpenCV thread per worker, so that workers do not fight over the cores."""
    os.environ.setdefault("LP_NUM_THREADS", "1")
    import cv2

    cv2.setNumThreads(1)


def _connect_ray(address: str) -> ModuleType:
    """The ray module, connected to the cluster at `address`; ConfigError when Ray or the cluster is missing."""
    try:
        import ray  # type: ignore[import-not-found]
    except ImportError as err:
        raise ConfigError(
            f"--ray {address}: no Ray cluster reached (Ray is not installed: pip install 'ari-twin[cluster]')"
        ) from err
    try:
        ray.init(address=address, ignore_reinit_error=True)
    except (ConnectionError, RuntimeError, ValueError) as err:
        first_line = (str(err).strip().splitlines() or [type(err).__name__])[0]
        raise ConfigError(f"--ray {address}: no Ray cluster reached ({first_line})") from err
    return ray
