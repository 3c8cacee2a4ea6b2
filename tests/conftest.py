"""Shared fixtures: compiled models, and the fact files of ../shared when they are there."""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
from pathlib import Path

import mujoco
import pytest
import yaml
from hypothesis import settings

from ari_twin.models import ARI_XML, SCENE_XML
from ari_twin.sim.robot import load_model
from ari_twin.sim.simulation import Simulation

SHARED_ARI = Path(__file__).resolve().parents[1].parent / "shared" / "ari"
# Property tests draw the same examples on every run and machine (CI never meets a new example by chance);
# exploring more is `pytest --hypothesis-seed=N` with this profile swapped for a random one.
settings.register_profile("repeatable", derandomize=True, database=None)
settings.load_profile("repeatable")

FIXTURES = Path(__file__).resolve().parent / "fixtures"


def shared_file(name: str) -> Path:
    """A file of ../shared/ari, or skip the test when the shared folder is absent."""
    path = SHARED_ARI / name
    if not path.is_file():
        pytest.skip(f"{path} is not available")
    return path


@pytest.fixture(scope="session")
def facts() -> dict:
    """ARI v1 fact table (../shared/ari/ari_v1_facts.yaml)."""
    return yaml.safe_load(shared_file("ari_v1_facts.yaml").read_text())


@pytest.fixture(scope="session")
def pal_motions_file() -> Path:
    """PAL's play_motion library for ARI v1."""
    return shared_file("ari_v1_motions.yaml")


@pytest.fixture(scope="session")
def robot_model() -> mujoco.MjModel:
    """ari.xml alone (no floor)."""
    return load_model(ARI_XML)


@pytest.fixture
def scene_model() -> mujoco.MjModel:
    """scene.xml, fresh for each test (tests may change model options)."""
    return load_model(SCENE_XML)


@pytest.fixture
def sim(scene_model: mujoco.MjModel) -> Simulation:
    """A simulation of scene.xml at the home keyframe, 100 Hz control."""
    return Simulation(scene_model, control_dt_s=0.01)
