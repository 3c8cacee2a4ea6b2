"""Physical constants of PAL Robotics' ARI v1, the figures the twin is built from.

Source, unless a line says otherwise: ARI v1 fact table (`shared/ari/ari_v1_facts.yaml`), itself read
from PAL's public robot description `ari_description` (ROS1 'ferrum' branch). Joint names, zero pose
and axis signs are the vendor's, so that PAL's play_motion files mean the same thing here.
Figures marked "estimate" are our own choices, pending identification on the real robot.
"""

from __future__ import annotations

import math
from typing import NamedTuple


class JointLimit(NamedTuple):
    """Limits of one actuated joint: position [rad], velocity [rad/s], effort [N m]."""

    lower_rad: float
    upper_rad: float
    velocity_rad_s: float
    effort_nm: float


# --- Actuated joints (fact table: joints[].lower/upper/velocity/effort) -------------------------
HEAD_JOINTS = ("head_1_joint", "head_2_joint")
ARM_LEFT_JOINTS = tuple(f"arm_left_{i}_joint" for i in range(1, 5))
ARM_RIGHT_JOINTS = tuple(f"arm_right_{i}_joint" for i in range(1, 5))
HAND_JOINTS = ("hand_left_fingers_joint", "hand_right_fingers_joint")
WHEEL_JOINTS = ("wheel_left_joint", "wheel_right_joint")
# Joints moved by position servos, in the order of PAL's motion files (arms, head) then hands.
POSITION_JOINTS = ARM_LEFT_JOINTS + ARM_RIGHT_JOINTS + HEAD_JOINTS + HAND_JOINTS

_SHOULDER = JointLimit(-2.0943951023931953, 2.0943951023931953, 1.95, 10.0)  # +-120 deg
_SHOULDER_LIFT = JointLimit(-0.08726646259971647, 2.705260340591211, 1.95, 10.0)  # -5..155 deg
_UPPER_ARM = JointLimit(-2.0943951023931953, 2.0943951023931953, 2.35, 5.0)
_ELBOW = JointLimit(-0.08726646259971647, 2.356194490192345, 2.35, 5.0)  # -5..135 deg
JOINT_LIMITS: dict[str, JointLimit] = {
    "head_1_joint": JointLimit(-1.3089969389957472, 1.3089969389957472, 3.0, 3.4),  # +-75 deg
    "head_2_joint": JointLimit(-0.2617993877991494, 0.4363323129985824, 3.0, 3.26),  # -15..25 deg
    **{f"arm_{side}_1_joint": _SHOULDER for side in ("left", "right")},
    **{f"arm_{side}_2_joint": _SHOULDER_LIFT for side in ("left", "right")},
    **{f"arm_{side}_3_joint": _UPPER_ARM for side in ("left", "right")},
    **{f"arm_{side}_4_joint": _ELBOW for side in ("left", "right")},
    **{name: JointLimit(0.0, 1.3089969389957472, 2.5, 4.0) for name in HAND_JOINTS},  # 0..75 deg
}
WHEEL_VELOCITY_MAX_RAD_S = 8.0
WHEEL_EFFORT_MAX_NM = 6.0

# Trajectory limits for ruckig. The vendor publishes velocity limits only; these are estimates,
# pending identification: about 2 s to full speed at the shoulders, and a jerk that reaches the
# acceleration limit in 0.1 s.
ACCELERATION_LIMIT_RAD_S2 = {"head": 6.0, "arm": 4.0, "hand": 6.0}
JERK_LIMIT_RAD_S3 = {"head": 60.0, "arm": 40.0, "hand": 60.0}
# Planned trajectories use this fraction of the velocity limits, leaving headroom for the servo's
# tracking transients so that measured speeds stay inside the limits too (our choice).
TRAJECTORY_VELOCITY_FRACTION = 0.9
# Trajectory targets keep this far from the hard limits. Head and arms: the vendor's controllers'
# soft margin (fact table: controllers.soft_limit_margin_rad). Hands close fully: PAL's home pose
# has the fingers at their lower limit, 0 rad.
SOFT_LIMIT_MARGIN_RAD = {"head": 0.07, "arm": 0.07, "hand": 0.0}


def joint_family(joint: str) -> str:
    """The limit family ("head", "arm" or "hand") of a position-controlled joint."""
    if joint in JOINT_LIMITS:
        return joint.split("_", 1)[0]
    raise KeyError(f"'{joint}' is not one of ARI's position-controlled joints; valid: {POSITION_JOINTS}")


# --- Position servos: gains are derived, not typed in ------------------------------------------
class ServoDesign(NamedTuple):
    """A second-order servo: kp = I w^2, kv = 2 zeta w I, with I the reflected inertia [kg m^2]."""

    natural_frequency_hz: float
    damping_ratio: float
    inertia_kg_m2: float

    @property
    def kp(self) -> float:
        """Stiffness [N m / rad]."""
        return self.inertia_kg_m2 * (2 * math.pi * self.natural_frequency_hz) ** 2

    @property
    def kv(self) -> float:
        """Damping [N m s / rad]."""
        return 2 * self.damping_ratio * 2 * math.pi * self.natural_frequency_hz * self.inertia_kg_m2


# Inertia = the compiled model's joint-space mass matrix diagonal at the home pose (links plus
# armature), rounded up; `tests/models/test_constants.py` recomputes it. Frequencies: estimates,
# chosen for stiff tracking at the 2 ms physics step (w dt <= 0.19).
JOINT_ARMATURE_KG_M2 = {"head": 0.005, "arm": 0.01, "hand": 0.001}  # estimate: geared motors
SERVOS: dict[str, ServoDesign] = {
    "head_pan": ServoDesign(15.0, 1.0, 0.009),
    "head_tilt": ServoDesign(15.0, 1.0, 0.017),
    "shoulder": ServoDesign(15.0, 1.0, 0.123),
    "upper_arm": ServoDesign(15.0, 1.0, 0.017),
    "elbow": ServoDesign(15.0, 1.0, 0.040),
    "hand": ServoDesign(10.0, 1.0, 0.002),
}
SERVO_OF_JOINT = {
    "head_1_joint": "head_pan",
    "head_2_joint": "head_tilt",
    **{f"arm_{s}_{i}_joint": "shoulder" for s in ("left", "right") for i in (1, 2)},
    **{f"arm_{s}_3_joint": "upper_arm" for s in ("left", "right")},
    **{f"arm_{s}_4_joint": "elbow" for s in ("left", "right")},
    **{name: "hand" for name in HAND_JOINTS},
}
# Wheel velocity servo: torque = kv (w_ref - w). Time constant I/kv with I the wheel's share of
# the base's mass reflected at the wheel, about 27 kg * 0.125^2 = 0.42 kg m^2: 0.42/60 = 7 ms.
WHEEL_VELOCITY_GAIN_NM_S = 60.0  # estimate

# --- Mobile base (fact table: base) -------------------------------------------------------------
WHEEL_RADIUS_M = 0.125
WHEEL_SEPARATION_M = 0.44
BASE_LINK_HEIGHT_M = 0.125
# The floor footprint in base_footprint: the body sections' widest extent (BODY_SECTIONS_M below),
# x -0.599..0.159, y +-0.271, as a rectangle's centre and half sizes, rounded out to the centimetre.
FOOTPRINT_CENTRE_M = (-0.22, 0.0)
FOOTPRINT_HALF_M = (0.38, 0.271)
BASE_LINEAR_VELOCITY_MAX_M_S = 1.0
BASE_LINEAR_VELOCITY_MIN_M_S = -0.2
BASE_LINEAR_ACCELERATION_MAX_M_S2 = 1.0
BASE_ANGULAR_VELOCITY_MAX_RAD_S = math.radians(120.0)
BASE_ANGULAR_ACCELERATION_MAX_RAD_S2 = math.radians(120.0)
CMD_VEL_TIMEOUT_S = 0.25  # fact table: controllers.mobile_base.cmd_vel_timeout_s

# --- Cameras --------------------------------------------------------------------------------------
FISHEYE_IMAGE_PX = (1280, 960)
FISHEYE_HORIZONTAL_FOV_RAD = 3.1415
FISHEYE_PITCH_UP_RAD = 0.33161255787892263  # 19 deg up (fact table); ari.xml's fisheye link pitch
HEAD_CAMERA_IMAGE_PX = (1280, 960)
HEAD_CAMERA_HORIZONTAL_FOV_RAD = math.radians(80.0)
# MuJoCo wants the vertical field of view: 2 atan(tan(40 deg) * 960/1280) = 64.2 deg.
HEAD_CAMERA_VERTICAL_FOV_DEG = math.degrees(
    2 * math.atan(math.tan(HEAD_CAMERA_HORIZONTAL_FOV_RAD / 2) * HEAD_CAMERA_IMAGE_PX[1] / HEAD_CAMERA_IMAGE_PX[0])
)
CAMERA_RATE_HZ = 30.0

# --- Microphones (fact table: torso_mic_front_link) ------------------------------------------------
TORSO_MIC_IN_BASE_LINK_M = (-0.12173, 0.0, 0.80332)

# --- Shape (fact table: shape; measured on the vendor's collision meshes) ----------------------
TOTAL_HEIGHT_M = 1.65
# Horizontal sections of the base and torso in base_link: (z, x_min, x_max, y_min, y_max) [m].
BODY_SECTIONS_M = (
    (-0.10, -0.117, 0.105, -0.271, 0.271),
    (-0.05, -0.595, 0.154, -0.271, 0.271),
    (0.00, -0.599, 0.159, -0.271, 0.271),
    (0.05, -0.599, 0.156, -0.271, 0.271),
    (0.10, -0.559, 0.149, -0.271, 0.271),
    (0.15, -0.478, 0.138, -0.233, 0.235),
    (0.20, -0.402, 0.125, -0.189, 0.191),
    (0.25, -0.350, 0.110, -0.172, 0.172),
    (0.30, -0.318, 0.095, -0.164, 0.164),
    (0.35, -0.303, 0.078, -0.159, 0.159),
    (0.40, -0.297, 0.060, -0.156, 0.156),
    (0.45, -0.294, 0.040, -0.151, 0.151),
    (0.50, -0.295, 0.019, -0.148, 0.148),
    (0.55, -0.303, -0.003, -0.147, 0.147),
    (0.60, -0.317, -0.027, -0.147, 0.147),
    (0.65, -0.330, -0.051, -0.145, 0.144),
    (0.70, -0.338, -0.075, -0.144, 0.144),
    (0.75, -0.331, -0.095, -0.142, 0.144),
    (0.80, -0.318, -0.109, -0.129, 0.129),
    (0.85, -0.310, -0.115, -0.113, 0.113),
    (0.90, -0.307, -0.116, -0.110, 0.112),
    (0.95, -0.314, -0.096, -0.123, 0.121),
    (1.00, -0.326, -0.069, -0.140, 0.140),
    (1.05, -0.335, -0.084, -0.154, 0.154),
    (1.10, -0.336, -0.102, -0.166, 0.166),
    (1.15, -0.326, -0.119, -0.178, 0.178),
    (1.20, -0.300, -0.145, -0.191, 0.147),
)

# --- Home pose: the last point of PAL's `start_ari` motion (fact table's motion library) ----------
HOME_POSITIONS_RAD = {
    "arm_left_1_joint": -0.2005,
    "arm_left_2_joint": 0.0494,
    "arm_left_3_joint": 0.0385,
    "arm_left_4_joint": 0.4014,
    "arm_right_1_joint": -0.2007,
    "arm_right_2_joint": 0.0491,
    "arm_right_3_joint": 0.051,
    "arm_right_4_joint": 0.402,
    "head_1_joint": 0.0,
    "head_2_joint": -0.0078,
    "hand_left_fingers_joint": 0.0,
    "hand_right_fingers_joint": 0.0,
}
