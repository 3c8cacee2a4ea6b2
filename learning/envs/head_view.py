"""What ARI's head camera sees: the gaze scene, field-of-view and occlusion tests, landmark heatmaps.

The *scene* (D6.5 gaze control) is the range of directions the head camera can see over the head's
joint range: pan [-75, 75] deg plus the camera's 80 deg horizontal field of view gives 230 deg of
azimuth; tilt [-15, 25] deg plus its 64.4 deg vertical field of view gives 104.4 deg of elevation.
Scene coordinates are normalised to 2 x 1 as in D6.5: u in [-1, 1] (left positive, like pan), v in
[-0.5, 0.5]; at full command the field of view moves 0.16 in u (8 % of the azimuth extent,
18.4 deg) and 0.11 in v (11 %, 11.5 deg) per step.

Visibility of a landmark, computed geometrically so that the fast mode needs no rendering: it is in
front of the camera and inside the image, no other person's body (a vertical cylinder of radius
0.2 m and the person's height) lies on the ray before it, and face landmarks (nose, eyes, ears) face
the camera. Furniture does not occlude here (our simplification).
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from ari_twin.base.geometry import rot2d
from ari_twin.models import ARI_XML
from ari_twin.models.ari_v1 import HEAD_CAMERA_HORIZONTAL_FOV_RAD, HEAD_CAMERA_VERTICAL_FOV_DEG, JOINT_LIMITS
from ari_twin.sim.audio import SoundMapConfig
from ari_twin.sim.people.avatar import LANDMARK_NAMES
from ari_twin.sim.people.social_force import SocialForceParameters

HEATMAP_CELLS = 7
HEATMAP_SIGMA_CELLS = 0.5  # a landmark's blob, in cells
SOUND_MAP_BINS = (14, 8)
PAN_STEP_SCENE = 0.16  # D6.5: field-of-view shift per step at full command, normalised scene units
TILT_STEP_SCENE = 0.11
BODY_RADIUS_M = SocialForceParameters().body_radius_m
_FACE = np.array([LANDMARK_NAMES.index(n) for n in ("nose", "right_eye", "left_eye")])
_PAN, _TILT = JOINT_LIMITS["head_1_joint"], JOINT_LIMITS["head_2_joint"]
_EARS = {LANDMARK_NAMES.index("right_ear"): -1.0, LANDMARK_NAMES.index("left_ear"): 1.0}  # side: +1 left


@dataclass(frozen=True, kw_only=True)
class GazeScene:
    """The head's reach and the camera's field of view [rad], and the scene they span."""

    pan_range_rad: tuple[float, float] = (_PAN.lower_rad, _PAN.upper_rad)
    tilt_range_rad: tuple[float, float] = (_TILT.lower_rad, _TILT.upper_rad)
    horizontal_fov_rad: float = HEAD_CAMERA_HORIZONTAL_FOV_RAD
    vertical_fov_rad: float = float(np.radians(HEAD_CAMERA_VERTICAL_FOV_DEG))

    @classmethod
    def with_fov_fraction(cls, horizontal: float, vertical: float) -> GazeScene:
        """ARI's head reach with a camera that sees `horizontal` of the scene's width and `vertical` of its
        height (fractions in (0, 1)): fov = f / (1 - f) x the joint range."""
        pan, tilt = cls.pan_range_rad, cls.tilt_range_rad
        return cls(
            horizontal_fov_rad=horizontal / (1 - horizontal) * (pan[1] - pan[0]),
            vertical_fov_rad=vertical / (1 - vertical) * (tilt[1] - tilt[0]),
        )

    @property
    def azimuth_range_rad(self) -> tuple[float, float]:
        """Azimuths the camera can see, relative to ARI's heading (left positive)."""
        half = self.horizontal_fov_rad / 2
        return (self.pan_range_rad[0] - half, self.pan_range_rad[1] + half)

    @property
    def elevation_range_rad(self) -> tuple[float, float]:
        """Elevations the camera can see (up positive; the vendor's tilt is positive looking down)."""
        half = self.vertical_fov_rad / 2
        return (-self.tilt_range_rad[1] - half, -self.tilt_range_rad[0] + half)

    @property
    def max_step_rad(self) -> np.ndarray:
        """Pan and tilt change (2,) [rad] per step at full command: 0.16 of the 2-wide, 0.11 of the 1-high scene."""
        width = np.subtract(*self.azimuth_range_rad[::-1])
        height = np.subtract(*self.elevation_range_rad[::-1])
        return np.array([PAN_STEP_SCENE / 2 * width, TILT_STEP_SCENE * height])

    def sound_map_config(self) -> SoundMapConfig:
        """The 14 x 8 sound-source map over the whole scene."""
        return SoundMapConfig(
            azimuth_range_rad=self.azimuth_range_rad, elevation_range_rad=self.elevation_range_rad, bins=SOUND_MAP_BINS
        )

    def scene_coordinates(self, pan_rad: float, tilt_rad: float) -> tuple[float, float]:
        """Centre of the field of view in normalised scene coordinates (u in [-1, 1], v in [-0.5, 0.5], up +)."""
        (a0, a1), (e0, e1) = self.azimuth_range_rad, self.elevation_range_rad
        return 2 * (pan_rad - a0) / (a1 - a0) - 1, (-tilt_rad - e0) / (e1 - e0) - 0.5


class HeadCameraKinematics:
    """The head camera's optical frame in base_footprint for any (pan, tilt), from ari.xml itself."""

    def __init__(self) -> None:
        self._model = mujoco.MjModel.from_xml_path(str(ARI_XML))
        self._data = mujoco.MjData(self._model)
        self._qpos = [self._model.jnt_qposadr[self._model.joint(n).id] for n in ("head_1_joint", "head_2_joint")]
        self._site = self._model.site("head_front_camera").id

    def optical_in_base(self, pan_rad: float, tilt_rad: float) -> tuple[np.ndarray, np.ndarray]:
        """Position (3,) [m] and rotation (3, 3) (columns: optical x right, y down, z forward)."""
        self._data.qpos[self._qpos] = pan_rad, tilt_rad
        mujoco.mj_kinematics(self._model, self._data)
        return self._data.site_xpos[self._site].copy(), self._data.site_xmat[self._site].reshape(3, 3).copy()

    def optical_in_world(self, base_pose: np.ndarray, pan_rad: float, tilt_rad: float) -> tuple[np.ndarray, np.ndarray]:
        """The optical frame in the world for ARI's planar pose (x [m], y [m], yaw [rad])."""
        position, rotation = self.optical_in_base(pan_rad, tilt_rad)
        yaw = np.eye(3)
        yaw[:2, :2] = rot2d(float(base_pose[2]))
        return yaw @ position + [base_pose[0], base_pose[1], 0.0], yaw @ rotation


@dataclass(frozen=True)
class CameraView:
    """Points seen by the head camera: normalised image coordinates (..., 2) in [-1, 1] when in the image
    (x right, y down), and whether each point is visible (...,)."""

    image_xy: np.ndarray
    visible: np.ndarray


def view_points(
    camera_position: np.ndarray,
    camera_rotation: np.ndarray,
    points: np.ndarray,
    people_xy: np.ndarray,
    heights_m: np.ndarray,
    scene: GazeScene,
) -> CameraView:
    """Project every person's points (N, K, 3) and test image bounds and occlusion by the others' bodies."""
    optical = (points - camera_position) @ camera_rotation  # (N, K, 3)
    depth = optical[..., 2]
    ahead = depth > 0.05
    safe = np.where(ahead, depth, 1.0)
    image_xy = np.stack(
        [
            optical[..., 0] / safe / np.tan(scene.horizontal_fov_rad / 2),
            optical[..., 1] / safe / np.tan(scene.vertical_fov_rad / 2),
        ],
        axis=-1,
    )
    inside = ahead & (np.abs(image_xy) <= 1.0).all(axis=-1)
    return CameraView(image_xy, inside & ~occluded(camera_position, points, people_xy, heights_m))


def occluded(
    camera_position: np.ndarray, points: np.ndarray, people_xy: np.ndarray, heights_m: np.ndarray
) -> np.ndarray:
    """Whether another person's body cylinder cuts the ray from the camera to each point (N, K, 3) of person n."""
    n = len(people_xy)
    ray = points - camera_position  # (N, K, 3)
    to_body = people_xy[None, None, :, :] - camera_position[:2]  # (1, 1, M, 2)
    flat = ray[..., None, :2]  # (N, K, 1, 2)
    length2 = np.maximum((flat**2).sum(-1), 1e-12)
    t = np.clip((to_body * flat).sum(-1) / length2, 0.0, 1.0)  # closest approach along the ray, (N, K, M)
    miss = ((camera_position[:2] + t[..., None] * flat - people_xy[None, None]) ** 2).sum(-1)
    height_at = camera_position[2] + t * ray[..., None, 2]
    blocks = (miss < BODY_RADIUS_M**2) & (height_at <= heights_m[None, None, :]) & (t < 1.0 - 1e-6)
    blocks[np.arange(n), :, np.arange(n)] = False  # a person's own body is handled by facing()
    return blocks.any(axis=-1)


def facing_camera(camera_position: np.ndarray, landmarks: np.ndarray, head_yaw_world: np.ndarray) -> np.ndarray:
    """(N, 18): False for face landmarks turned away from the camera (eyes and nose: the face; ears: their side)."""
    seen = np.ones(landmarks.shape[:2], dtype=bool)
    forward = np.stack([np.cos(head_yaw_world), np.sin(head_yaw_world)], axis=-1)  # (N, 2)
    left = np.stack([-forward[:, 1], forward[:, 0]], axis=-1)
    to_camera = camera_position[:2] - landmarks[..., :2]  # (N, 18, 2)
    seen[:, _FACE] = (to_camera[:, _FACE] * forward[:, None]).sum(-1) > 0
    for index, side in _EARS.items():
        seen[:, index] = (to_camera[:, index] * left).sum(-1) * side > 0
    return seen


HEATMAP_FLOOR = 1e-6  # heatmap values below this are 0


def landmark_heatmaps(view: CameraView) -> np.ndarray:
    """(18, 7, 7) heatmaps in [0, 1] (rows: image y down, columns: x right) from landmarks viewed (N, 18)."""
    centres = -1.0 + (2 * np.arange(HEATMAP_CELLS) + 1) / HEATMAP_CELLS
    sigma = HEATMAP_SIGMA_CELLS * 2.0 / HEATMAP_CELLS
    x, y = view.image_xy[..., 0], view.image_xy[..., 1]  # (N, 18)
    gx = np.exp(-((x[..., None] - centres) ** 2) / (2 * sigma**2))  # (N, 18, 7)
    gy = np.exp(-((y[..., None] - centres) ** 2) / (2 * sigma**2))
    blobs = gy[..., :, None] * gx[..., None, :] * view.visible[..., None, None]  # (N, 18, 7, 7)
    if len(blobs) == 0:
        return np.zeros((len(LANDMARK_NAMES), HEATMAP_CELLS, HEATMAP_CELLS))
    heatmaps = blobs.max(axis=0)
    # Gaussian tails far from a landmark: zero, not float32 subnormals (they slow every network layer 1.5-2x)
    return np.where(heatmaps < HEATMAP_FLOOR, 0.0, heatmaps)
