"""Simulation of ARI in MuJoCo: loading the robot, stepping physics, rendering, the command line.

Rendering is off-screen through EGL unless MUJOCO_GL says otherwise (`MUJOCO_GL=osmesa` for a
software context without EGL). The default must be set before MuJoCo is imported.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
