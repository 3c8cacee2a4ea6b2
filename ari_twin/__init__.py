"""ARI twin: a MuJoCo digital twin of PAL Robotics' ARI social robot, with learned controllers.

One import package over the repository's folders (see pyproject.toml's package-dir), layered from
the bottom up: `base` → `models` → `sim` → `controllers` → `gesture_retarget`, `perception`,
`learning` → `cli`. Importing it sets the off-screen GL default before anything imports MuJoCo.
"""

from ari_twin.base import gl as _gl  # noqa: F401  (MUJOCO_GL=egl unless the environment says otherwise)
