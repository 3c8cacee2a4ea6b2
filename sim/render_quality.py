"""Render profiles shared by every off-screen renderer, and camera/site lookups with helpful errors.

"fast" (the default on CPUs) turns off shadows, reflections and multisampling, which dominate
software-rendering time; "full" keeps them.
"""

from __future__ import annotations

from typing import Literal

import mujoco
import numpy as np

from ari_twin.base.errors import ConfigError

RenderQuality = Literal["fast", "full"]


def prepare_model(model: mujoco.MjModel, width: int, height: int, quality: str) -> None:
    """Before a GL context is made: check the request, grow the off-screen buffer, set multisampling."""
    if width <= 0 or height <= 0:
        raise ConfigError(f"image size must be positive, got {width}x{height}")
    if quality not in ("fast", "full"):
        raise ConfigError(f"unknown render quality '{quality}'; valid: fast, full")
    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    if quality == "fast":
        model.vis.quality.offsamples = 0


def set_scene_quality(flags: np.ndarray, quality: str) -> None:
    """Shadows and reflections on for "full", off for "fast", in a scene's render flags."""
    flags[mujoco.mjtRndFlag.mjRND_SHADOW] = quality == "full"
    flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = quality == "full"


def named(model: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    """The id of a camera, site, ... named `name`; ConfigError listing the valid names if there is none."""
    index = mujoco.mj_name2id(model, kind, name)
    if index < 0:
        count = {mujoco.mjtObj.mjOBJ_CAMERA: model.ncam, mujoco.mjtObj.mjOBJ_SITE: model.nsite}.get(kind, 0)
        valid = [mujoco.mj_id2name(model, kind, i) for i in range(count)]
        what = kind.name.removeprefix("mjOBJ_").lower()
        raise ConfigError(f"unknown {what} '{name}'; valid: {valid}")
    return index
