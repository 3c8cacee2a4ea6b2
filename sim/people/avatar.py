"""Simulated people's bodies: articulated kinematic avatars (mocap bodies) and their animation.

Each person is 16 mocap bodies (pelvis, torso, neck, head, and per side upper arm, forearm, hand,
thigh, shin, foot), posed every update from a small kinematic skeleton: a walking gait driven by the
person's speed (hip and knee swing, arm swing, vertical bob), idle sway when standing, conversational
arm gestures while speaking, and the head turned toward an attention target. Contacts are off for all
their geoms: people are never pushed, and never push. Proportions are fractions of body height from
Drillis and Contini (1966), anthropometric segment lengths.

Frames: a person's body frame has x forward, y left, z up, origin on the floor under the pelvis.
Each limb body's own frame has the limb along -z from its proximal joint.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from dm_control import mjcf

from ari_twin.sim.people.vector_math import clamp

# Segment lengths and widths as fractions of height (Drillis and Contini 1966).
PELVIS_HEIGHT = 0.530
SHOULDER_HEIGHT = 0.818
SHOULDER_WIDTH = 0.259
HIP_WIDTH = 0.191
UPPER_ARM = 0.186
FOREARM = 0.146
HAND = 0.108
THIGH = 0.245
SHIN = 0.246
ANKLE_HEIGHT = 0.039
FOOT_LENGTH = 0.152
NECK = 0.052
HEAD_RADIUS = 0.062
HEAD_CENTRE_ABOVE_NECK = 0.075  # neck top to head centre, fraction of height

LIMB_SEGMENTS = ("upper_arm", "forearm", "hand", "thigh", "shin", "foot")
SEGMENTS = (
    "pelvis",
    "torso",
    "neck",
    "head",
    *(f"{s}_{side}" for side in ("left", "right") for s in LIMB_SEGMENTS),
)
# OpenPose / COCO-18 landmarks, in order: (name, segment body, position in that body as fraction of height).
LANDMARKS = (
    ("nose", "head", (HEAD_RADIUS, 0.0, -0.01)),
    ("neck", "torso", (0.0, 0.0, 0.0)),
    ("right_shoulder", "upper_arm_right", (0.0, 0.0, 0.0)),
    ("right_elbow", "forearm_right", (0.0, 0.0, 0.0)),
    ("right_wrist", "hand_right", (0.0, 0.0, 0.0)),
    ("left_shoulder", "upper_arm_left", (0.0, 0.0, 0.0)),
    ("left_elbow", "forearm_left", (0.0, 0.0, 0.0)),
    ("left_wrist", "hand_left", (0.0, 0.0, 0.0)),
    ("right_hip", "thigh_right", (0.0, 0.0, 0.0)),
    ("right_knee", "shin_right", (0.0, 0.0, 0.0)),
    ("right_ankle", "foot_right", (0.0, 0.0, 0.0)),
    ("left_hip", "thigh_left", (0.0, 0.0, 0.0)),
    ("left_knee", "shin_left", (0.0, 0.0, 0.0)),
    ("left_ankle", "foot_left", (0.0, 0.0, 0.0)),
    ("right_eye", "head", (0.052, -0.022, 0.015)),
    ("left_eye", "head", (0.052, 0.022, 0.015)),
    ("right_ear", "head", (0.0, -0.9 * HEAD_RADIUS, 0.0)),  # on the skin ellipsoid (y semi-axis 0.9 r)
    ("left_ear", "head", (0.0, 0.9 * HEAD_RADIUS, 0.0)),
)
LANDMARK_NAMES = tuple(name for name, _, _ in LANDMARKS)
# Landmarks on the head's surface (seen only from their side of the head); the others are joint centres.
SURFACE_LANDMARKS = ("nose", "right_eye", "left_eye", "right_ear", "left_ear")


def landmark_part(landmark: str) -> tuple[str, ...]:
    """The segments whose pixels show a landmark: the head for the face's, the two segments that meet at a
    joint for the others (the elbow: upper arm and forearm; the neck: torso and neck)."""
    segment = dict((name, seg) for name, seg, _ in LANDMARKS)[landmark]
    if landmark in SURFACE_LANDMARKS:
        return (segment,)
    if landmark == "neck":
        return ("torso", "neck")
    kind, side = segment.rsplit("_", 1)
    proximal = {"upper_arm": "torso", "thigh": "pelvis"}.get(kind)
    parent = proximal or f"{LIMB_SEGMENTS[LIMB_SEGMENTS.index(kind) - 1]}_{side}"
    return (parent, segment)


SKIN_TONES = ((0.98, 0.84, 0.72), (0.90, 0.72, 0.58), (0.76, 0.57, 0.42), (0.55, 0.38, 0.26), (0.36, 0.24, 0.16))
HAIR_COLOURS = ((0.08, 0.06, 0.05), (0.30, 0.18, 0.10), (0.65, 0.48, 0.25), (0.55, 0.55, 0.55), (0.45, 0.12, 0.06))
CLOTHING = (
    (0.15, 0.25, 0.55),
    (0.60, 0.12, 0.12),
    (0.20, 0.45, 0.25),
    (0.85, 0.85, 0.80),
    (0.25, 0.25, 0.28),
    (0.70, 0.55, 0.20),
    (0.45, 0.30, 0.55),
    (0.10, 0.45, 0.55),
)


@dataclass(frozen=True)
class PersonLook:
    """What one person looks like: height [m], build (width scale), colours (RGB in [0, 1])."""

    height_m: float
    build: float
    skin: tuple[float, float, float]
    hair: tuple[float, float, float]
    shirt: tuple[float, float, float]
    trousers: tuple[float, float, float]


def sample_look(rng: np.random.Generator) -> PersonLook:
    """A random person: height uniform in 1.50..1.95 m, build 0.85..1.2, colours from palettes."""

    def pick(palette: tuple) -> tuple[float, float, float]:
        return tuple(float(v) for v in palette[rng.integers(len(palette))])  # type: ignore[return-value]

    shirt, trousers = rng.choice(len(CLOTHING), size=2, replace=False)
    return PersonLook(
        height_m=float(rng.uniform(1.50, 1.95)),
        build=float(rng.uniform(0.85, 1.2)),
        skin=pick(SKIN_TONES),
        hair=pick(HAIR_COLOURS),
        shirt=tuple(float(v) for v in CLOTHING[shirt]),  # type: ignore[arg-type]
        trousers=tuple(float(v) for v in CLOTHING[trousers]),  # type: ignore[arg-type]
    )


def add_avatar(worldbody: mjcf.Element, name: str, look: PersonLook) -> None:
    """Add one person's 16 mocap bodies, their geoms (no contacts) and the 18 landmark sites."""
    h, w = look.height_m, look.build
    rgba = {k: (*getattr(look, k), 1.0) for k in ("skin", "hair", "shirt", "trousers")}
    common = {"contype": 0, "conaffinity": 0, "group": 1}

    def body(segment: str) -> mjcf.Element:
        return worldbody.add("body", name=f"{name}_{segment}", mocap=True)

    pelvis = body("pelvis")
    pelvis.add(
        "geom",
        type="ellipsoid",
        size=[0.10 * h * w * 0.55, HIP_WIDTH * h * w * 0.62, 0.06 * h],
        rgba=rgba["trousers"],
        **common,
    )
    torso = body("torso")  # origin at the neck base, the torso hangs down to the pelvis
    torso_length = (SHOULDER_HEIGHT - PELVIS_HEIGHT) * h
    torso.add(
        "geom",
        type="ellipsoid",
        pos=[0, 0, -0.5 * torso_length],
        size=[0.075 * h * w, 0.5 * SHOULDER_WIDTH * h * w * 0.92, 0.55 * torso_length],
        rgba=rgba["shirt"],
        **common,
    )
    neck = body("neck")
    neck.add(
        "geom", type="capsule", fromto=[0, 0, 0, 0, 0, NECK * h], size=[0.028 * h * w], rgba=rgba["skin"], **common
    )
    head = body("head")
    r = HEAD_RADIUS * h
    head.add("geom", type="ellipsoid", size=[r * 1.05, r * 0.9, r * 1.15], rgba=rgba["skin"], **common)
    head.add(
        "geom",
        type="ellipsoid",
        pos=[-0.2 * r, 0, 0.45 * r],
        size=[r * 0.95, r * 0.92, r * 0.8],
        rgba=rgba["hair"],
        **common,
    )
    head.add(
        "geom",
        type="capsule",
        fromto=[0.95 * r, 0, 0.05 * r, 1.18 * r, 0, -0.1 * r],
        size=[0.13 * r],
        rgba=rgba["skin"],
        **common,
    )  # nose
    for eye_side in (1, -1):
        head.add(
            "geom",
            type="sphere",
            pos=[0.86 * r, eye_side * 0.36 * r, 0.22 * r],
            size=[0.12 * r],
            rgba=(0.05, 0.05, 0.08, 1),
            **common,
        )  # eyes
    head.add(
        "geom",
        type="ellipsoid",
        pos=[0.9 * r, 0, -0.45 * r],
        size=[0.08 * r, 0.3 * r, 0.07 * r],
        rgba=(0.55, 0.15, 0.18, 1),
        **common,
    )  # mouth
    limbs = {
        "upper_arm": (UPPER_ARM, 0.042 * w, "shirt"),
        "forearm": (FOREARM, 0.034 * w, "skin"),
        "hand": (HAND * 0.8, 0.03 * w, "skin"),
        "thigh": (THIGH, 0.062 * w, "trousers"),
        "shin": (SHIN, 0.046 * w, "trousers"),
    }
    for side in ("left", "right"):
        for segment, (length, radius, cloth) in limbs.items():
            b = body(f"{segment}_{side}")
            b.add(
                "geom",
                type="capsule",
                fromto=[0, 0, 0, 0, 0, -length * h + radius * h],
                size=[radius * h],
                rgba=rgba[cloth],
                **common,
            )
        foot = body(f"foot_{side}")
        foot.add(
            "geom",
            type="box",
            pos=[0.3 * FOOT_LENGTH * h, 0, -0.5 * ANKLE_HEIGHT * h],
            size=[0.5 * FOOT_LENGTH * h, 0.045 * h * w * 0.6, 0.5 * ANKLE_HEIGHT * h],
            rgba=(0.1, 0.1, 0.1, 1),
            **common,
        )
    bodies = {s: worldbody.find("body", f"{name}_{s}") for s in SEGMENTS}
    for landmark, segment, position in LANDMARKS:
        bodies[segment].add("site", name=f"{name}_{landmark}", pos=[v * h for v in position], size=[0.01], group=5)


def _rot(axis: int, angle: np.ndarray) -> np.ndarray:
    """Rotations (N, 3, 3) by angles (N,) [rad] about the x (0), y (1) or z (2) axis."""
    c, s = np.cos(angle), np.sin(angle)
    out = np.zeros((*np.shape(angle), 3, 3))
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    out[..., axis, axis] = 1.0
    out[..., i, i], out[..., j, j] = c, c
    out[..., i, j], out[..., j, i] = -s, s
    return out


@dataclass(frozen=True)
class CrowdPose:
    """What drives every person's pose at an instant; arrays (N,): [m], [rad], [m/s], [s]."""

    x: np.ndarray
    y: np.ndarray
    heading: np.ndarray
    speed: np.ndarray
    gait_phase: np.ndarray
    speaking: np.ndarray
    head_yaw: np.ndarray  # relative to the body heading
    gesture_phase: np.ndarray
    time_s: float


def pose_segments(heights: np.ndarray, builds: np.ndarray, state: CrowdPose) -> tuple[np.ndarray, np.ndarray]:
    """World positions (N, 16, 3) [m] and rotations (N, 16, 3, 3) of every segment body, in SEGMENTS order."""
    h = np.asarray(heights, float)[:, None]  # (N, 1) to scale vectors (N, 3)
    n = len(heights)
    walk = clamp(state.speed / 1.3, 0.0, 1.0)
    base = _rot(2, state.heading)

    def apply(rotation: np.ndarray, vectors: np.ndarray) -> np.ndarray:
        return (rotation @ vectors[:, :, None])[:, :, 0]

    def column(x: np.ndarray | float, y: np.ndarray | float, z: np.ndarray | float) -> np.ndarray:
        out = np.empty((n, 3))
        out[:, 0], out[:, 1], out[:, 2] = x, y, z
        return out

    origin = column(state.x, state.y, 0.0)
    bob = 0.012 * h[:, 0] * walk * np.cos(2 * state.gait_phase)
    sway = 0.02 * (1 - walk) * np.sin(0.6 * state.time_s + state.heading)
    pelvis = origin + apply(base, column(0.0, 0.0, PELVIS_HEIGHT * h[:, 0] + bob))
    trunk = base @ _rot(0, sway) @ _rot(1, 0.05 * walk)  # a slight forward lean when walking
    neck_base = pelvis + apply(trunk, column(0.0, 0.0, (SHOULDER_HEIGHT - PELVIS_HEIGHT) * h[:, 0]))
    head = neck_base + apply(trunk, column(0.0, 0.0, (NECK + HEAD_CENTRE_ABOVE_NECK) * h[:, 0]))
    poses = {
        "pelvis": (pelvis, base),
        "torso": (neck_base, trunk),
        "neck": (neck_base, trunk),
        "head": (head, trunk @ _rot(2, state.head_yaw) @ _rot(1, np.full(n, 0.08))),
    }
    gesturing = state.speaking & (walk < 0.2)
    for sign, side, offset in ((1.0, "left", 0.0), (-1.0, "right", np.pi)):
        leg_phase = state.gait_phase + offset
        hip = pelvis + apply(base, column(0.0, sign * 0.5 * HIP_WIDTH * h[:, 0] * builds, 0.0))
        thigh = base @ _rot(1, -0.45 * walk * np.sin(leg_phase))
        knee = hip + apply(thigh, column(0.0, 0.0, -THIGH * h[:, 0]))
        shin = thigh @ _rot(1, 0.05 + 0.9 * walk * np.maximum(0.0, np.sin(leg_phase + 1.2)))
        ankle = knee + apply(shin, column(0.0, 0.0, -SHIN * h[:, 0]))
        gesture = np.sin(state.gesture_phase + (2.1 if side == "left" else 0.0))
        # Arms swing against the same-side leg; while speaking and standing, they gesture.
        flex = np.where(gesturing, 0.55 + 0.35 * gesture, -0.5 * walk * np.sin(leg_phase))
        abduction = np.where(gesturing, 0.25 + 0.15 * gesture, 0.08)
        elbow = np.where(gesturing, 1.25 + 0.3 * np.sin(1.7 * state.gesture_phase), 0.25 + 0.35 * walk)
        shoulder = neck_base + apply(
            trunk, column(0.0, sign * 0.5 * SHOULDER_WIDTH * h[:, 0] * builds, -0.02 * h[:, 0])
        )
        upper = trunk @ _rot(0, sign * abduction) @ _rot(1, -flex)
        elbow_point = shoulder + apply(upper, column(0.0, 0.0, -UPPER_ARM * h[:, 0]))
        fore = upper @ _rot(1, -elbow)
        wrist = elbow_point + apply(fore, column(0.0, 0.0, -FOREARM * h[:, 0]))
        poses.update(
            {
                f"upper_arm_{side}": (shoulder, upper),
                f"forearm_{side}": (elbow_point, fore),
                f"hand_{side}": (wrist, fore),
                f"thigh_{side}": (hip, thigh),
                f"shin_{side}": (knee, shin),
                f"foot_{side}": (ankle, base),
            }
        )
    positions = np.stack([poses[s][0] for s in SEGMENTS], axis=1)
    rotations = np.stack([poses[s][1] for s in SEGMENTS], axis=1)
    return positions, rotations


_LANDMARK_SEGMENTS = np.array([SEGMENTS.index(segment) for _, segment, _ in LANDMARKS])
_LANDMARK_OFFSETS = np.array([offset for _, _, offset in LANDMARKS])  # (18, 3), fractions of height


def landmark_positions(heights: np.ndarray, builds: np.ndarray, state: CrowdPose) -> np.ndarray:
    """World positions (N, 18, 3) [m] of every person's COCO-18 landmarks (the sites add_avatar places)."""
    positions, rotations = pose_segments(heights, builds, state)
    offsets = np.asarray(heights, float)[:, None, None] * _LANDMARK_OFFSETS[None]  # (N, 18, 3)
    rotations = rotations[:, _LANDMARK_SEGMENTS]  # (N, 18, 3, 3)
    return positions[:, _LANDMARK_SEGMENTS] + np.einsum("nlij,nlj->nli", rotations, offsets)


def matrices_to_quats(rotations: np.ndarray) -> np.ndarray:
    """Unit quaternions wxyz (..., 4) of rotation matrices (..., 3, 3), w >= 0 (Shepperd's method)."""
    m = rotations
    trace = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    candidates = np.stack(
        [
            np.stack(
                [1 + trace, m[..., 2, 1] - m[..., 1, 2], m[..., 0, 2] - m[..., 2, 0], m[..., 1, 0] - m[..., 0, 1]], -1
            ),
            np.stack(
                [
                    m[..., 2, 1] - m[..., 1, 2],
                    1 + 2 * m[..., 0, 0] - trace,
                    m[..., 0, 1] + m[..., 1, 0],
                    m[..., 0, 2] + m[..., 2, 0],
                ],
                -1,
            ),
            np.stack(
                [
                    m[..., 0, 2] - m[..., 2, 0],
                    m[..., 0, 1] + m[..., 1, 0],
                    1 + 2 * m[..., 1, 1] - trace,
                    m[..., 1, 2] + m[..., 2, 1],
                ],
                -1,
            ),
            np.stack(
                [
                    m[..., 1, 0] - m[..., 0, 1],
                    m[..., 0, 2] + m[..., 2, 0],
                    m[..., 1, 2] + m[..., 2, 1],
                    1 + 2 * m[..., 2, 2] - trace,
                ],
                -1,
            ),
        ],
        axis=-2,
    )
    diagonal = np.stack([trace, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]], -1)
    best = np.take_along_axis(candidates, np.argmax(diagonal, -1)[..., None, None], axis=-2)[..., 0, :]
    quats = best / np.linalg.norm(best, axis=-1, keepdims=True)
    return np.where(quats[..., :1] < 0, -quats, quats)
