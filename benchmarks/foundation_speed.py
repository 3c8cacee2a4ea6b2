"""Speed of the robot and its controllers: physics, ruckig, Pinocchio, off-screen rendering.

Run with `make bench` (all of them) or `python -m benchmarks.foundation_speed`. Each number is the median of
repeated runs, single-threaded. Prints a Markdown table to paste into BENCHMARKS.md.
"""

from __future__ import annotations

import ari_twin  # noqa: F401  (first: it sets the off-screen GL default before MuJoCo is imported)

# isort: split
import os
import platform
import statistics
import time
from collections.abc import Callable

import mujoco
import numpy as np
import pinocchio as pin
import ruckig

from ari_twin.controllers.ari import AriController
from ari_twin.controllers.limits import JointLimits
from ari_twin.controllers.play_motion import load_motions
from ari_twin.controllers.trajectory import JointTrajectoryController
from ari_twin.models import SCENE_XML, ari_v1
from ari_twin.sim.kinematics import build_pinocchio_model, pinocchio_configuration
from ari_twin.sim.motion_library import default_motions_path
from ari_twin.sim.robot import load_model, reset_to_home
from ari_twin.sim.simulation import Simulation
from ari_twin.sim.video import OffscreenRenderer

REPEATS = 5


def median_time(run: Callable[[], None], repeats: int = REPEATS) -> float:
    """Median wall time of `run` [s]."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def physics_idle(steps: int = 20_000) -> float:
    """Physics steps per second of scene.xml at home, no controller."""
    model = load_model(SCENE_XML)
    data = mujoco.MjData(model)
    reset_to_home(model, data)
    return steps / median_time(lambda: [mujoco.mj_step(model, data) for _ in range(steps)])


def physics_during_motion() -> tuple[float, float]:
    """(physics steps/s, real-time factor) playing the `wave` (or `greet`) motion with all controllers."""
    sim = Simulation(load_model(SCENE_XML))
    library = load_motions(default_motions_path())
    motion = library.get("wave") or library["greet"]
    controller = AriController(sim)

    def play() -> None:
        sim.reset()
        controller.reset()
        controller.play(motion)
        for _ in range(round(motion.duration_s / sim.control_dt_s)):
            controller.step()

    seconds = median_time(play, 3)
    steps = round(motion.duration_s / sim.model.opt.timestep)
    return steps / seconds, motion.duration_s / seconds


def ruckig_cycle() -> tuple[float, float]:
    """Time per 10-DoF control cycle [us]: (following a plan, replanning every cycle).

    Replanning goes through set_position_target, which also samples the plan at every tick and the
    stop from the target against the limits: the whole safe path, not ruckig alone.
    """
    joints = ari_v1.ARM_LEFT_JOINTS + ari_v1.ARM_RIGHT_JOINTS + ari_v1.HEAD_JOINTS
    controller = JointTrajectoryController(JointLimits.for_joints(joints), 0.002)
    start = np.array([ari_v1.HOME_POSITIONS_RAD[n] for n in joints])
    cycles = 2000
    rng = np.random.default_rng(0)

    def follow() -> None:
        controller.reset(start)
        controller.set_position_target(start + 0.5)
        for _ in range(cycles):
            controller.update()

    def replan() -> None:
        controller.reset(start)
        for _ in range(cycles):
            controller.set_position_target(start + 0.3 + 0.01 * rng.standard_normal(len(joints)))
            controller.update()

    return median_time(follow) / cycles * 1e6, median_time(replan) / cycles * 1e6


def ruckig_raw_replan() -> float:
    """ruckig alone: one 10-DoF online update with a new target every cycle [us]."""
    otg, inp, out = ruckig.Ruckig(10, 0.002), ruckig.InputParameter(10), ruckig.OutputParameter(10)
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1.9] * 10, [4.0] * 10, [40.0] * 10
    targets = 0.3 + 0.01 * np.random.default_rng(0).standard_normal((2000, 10))

    def run() -> None:
        inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0] * 10, [0.0] * 10, [0.0] * 10
        for target in targets:
            inp.target_position = target
            otg.update(inp, out)
            out.pass_to_input(inp)

    return median_time(run) / len(targets) * 1e6


def pinocchio_timing() -> tuple[float, float]:
    """(forward kinematics with all frames, full Jacobian of one frame) [us]."""
    model = load_model(SCENE_XML)
    pin_model = build_pinocchio_model(model)
    pin_data = pin_model.createData()
    q = pinocchio_configuration(pin_model, model, model.key("home").qpos)
    frame = pin_model.getFrameId("arm_right_tool_link")
    n = 20_000
    fk = median_time(lambda: [pin.framesForwardKinematics(pin_model, pin_data, q) for _ in range(n)]) / n
    jac = median_time(lambda: [pin.computeFrameJacobian(pin_model, pin_data, q, frame) for _ in range(n)]) / n
    return fk * 1e6, jac * 1e6


def render_fps(quality: str, frames: int = 60) -> float:
    """Off-screen 640x480 frames per second from the observer camera."""
    model = load_model(SCENE_XML)
    data = mujoco.MjData(model)
    reset_to_home(model, data)
    renderer = OffscreenRenderer(model, 640, 480, quality)  # type: ignore[arg-type]
    renderer.render(data, "front_three_quarter")
    fps = frames / median_time(lambda: [renderer.render(data, "front_three_quarter") for _ in range(frames)], 3)
    renderer.close()
    return fps


def main() -> None:
    """Run every benchmark and print the table."""
    idle = physics_idle()
    motion_sps, motion_rtf = physics_during_motion()
    follow_us, replan_us = ruckig_cycle()
    raw_us = ruckig_raw_replan()
    fk_us, jac_us = pinocchio_timing()
    fast, full = render_fps("fast"), render_fps("full")
    machine = platform.processor() or platform.machine()
    print(f"machine: {machine}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"mujoco {mujoco.__version__}, pinocchio {pin.__version__}")
    print("| measurement | result | target |")
    print("|---|---|---|")
    print(f"| physics, scene idle | {idle:,.0f} steps/s ({idle * 0.002:.0f}x real time) | >= 20,000 steps/s |")
    print(
        f"| physics + all controllers, playing a motion | {motion_sps:,.0f} steps/s ({motion_rtf:.0f}x real time) | |"
    )
    print(f"| ruckig, 10-DoF cycle following a plan | {follow_us:.2f} us | <= 20 us |")
    print(f"| ruckig alone, 10-DoF update with a new target every cycle | {raw_us:.2f} us | <= 20 us |")
    print(f"| set_position_target + update, new target every cycle (limit checks) | {replan_us:.2f} us | |")
    print(f"| Pinocchio forward kinematics (all frames) | {fk_us:.2f} us | |")
    print(f"| Pinocchio frame Jacobian (arm_right_tool_link) | {jac_us:.2f} us | |")
    print(f"| render 640x480, fast profile | {fast:.0f} frames/s | |")
    print(f"| render 640x480, full quality | {full:.0f} frames/s | |")


if __name__ == "__main__":
    main()
