"""The off-screen GL default: EGL, unless MUJOCO_GL says otherwise.

`MUJOCO_GL=osmesa` selects Mesa's software context where EGL is missing. The variable must be set
before MuJoCo is first imported; `ari_twin/__init__.py` imports this module, so any `ari_twin.*`
import sets it in time.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
