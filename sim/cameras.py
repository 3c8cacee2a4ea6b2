"""ARI's cameras: the torso fisheye with an exact Kannala-Brandt lens, and the head's pinhole camera.

Fisheye lens (Kannala and Brandt 2006, OpenCV's `cv2.fisheye` convention):
    theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),  u = fx theta_d cos(phi) + cx, ...
theta is the angle from the optical axis (z forward, x right, y down), computed with atan2 so rays at
and past 90 deg work (OpenCV's own functions cannot). Defaults reproduce the vendor's simulated lens
r = c1 f tan(theta / c2), c2 = 4, scaled so the 180 deg horizontal field fills the image width: the
k's are the Taylor coefficients of 4 tan(theta / 4) / theta, k1 = 1/48, k2 = 1/1920, k3 = 17/1290240,
k4 = 31/92897280 (the next term is below 1e-5 relative at 115 deg), and fx = fy = (W/2) / theta_d(90 deg):
386.3 px at 1280 px wide. c1 cancels in the scaling.

Rendering: the scene is rendered as cube-map faces from the camera's site (MuJoCo's own cameras are
not needed: the OpenGL camera is set directly, so this works on any model with such a site), each
face a little wider than 90 deg so interpolation never reaches a face border, and resampled with
`cv2.remap`: colour bilinearly, radial depth [m] and instance segmentation nearest-neighbour.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import cv2
import mujoco
import numpy as np

from ari_twin.base.errors import ConfigError
from ari_twin.models.ari_v1 import FISHEYE_HORIZONTAL_FOV_RAD, FISHEYE_IMAGE_PX
from ari_twin.sim.render_quality import named, prepare_model, set_scene_quality

TAN_QUARTER_COEFFICIENTS = (1 / 48, 1 / 1920, 17 / 1290240, 31 / 92897280)
_FACE_PAD = 1.04  # faces span tan = +-1.04 (92.2 deg): room for bilinear sampling at the seams
# Cube faces as rotations from the face camera's optical frame to the fisheye's optical frame.
_FACES = {
    "front": np.eye(3),
    "right": np.array([[0, 0, 1], [0, 1, 0], [-1, 0, 0]], float),  # face z = fisheye +x
    "left": np.array([[0, 0, -1], [0, 1, 0], [1, 0, 0]], float),
    "down": np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float),  # face z = fisheye +y
    "up": np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0]], float),
    "back": np.array([[-1, 0, 0], [0, 1, 0], [0, 0, -1]], float),
}


@dataclass(frozen=True)
class KannalaBrandtLens:
    """Intrinsics [px] and distortion of a Kannala-Brandt fisheye lens, for an image of width x height."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    k: tuple[float, float, float, float]

    @classmethod
    def vendor_default(
        cls,
        width: int = FISHEYE_IMAGE_PX[0],
        height: int = FISHEYE_IMAGE_PX[1],
        horizontal_fov_rad: float = FISHEYE_HORIZONTAL_FOV_RAD,
    ) -> KannalaBrandtLens:
        """The vendor's simulated ARI lens, the field of view across the image width, centred."""
        if width <= 0 or height <= 0:
            raise ConfigError(f"fisheye image size must be positive, got {width}x{height}")
        k = TAN_QUARTER_COEFFICIENTS
        f = (width / 2) / _distorted_angle(np.array(horizontal_fov_rad / 2), k)
        return cls(width, height, float(f), float(f), width / 2, height / 2, k)

    def intrinsics(self) -> tuple[np.ndarray, np.ndarray]:
        """(K (3, 3), D (4,)) in OpenCV's fisheye convention."""
        camera_matrix = np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])
        return camera_matrix, np.array(self.k)

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (N, 2) of points (N, 3) in the optical frame (any direction but exactly backwards)."""
        p = np.atleast_2d(np.asarray(points, float))
        radial = np.hypot(p[:, 0], p[:, 1])
        theta = np.arctan2(radial, p[:, 2])
        theta_d = _distorted_angle(theta, self.k)
        scale = np.where(radial > 0, theta_d / np.maximum(radial, 1e-300), 0.0)
        return np.column_stack([self.fx * p[:, 0] * scale + self.cx, self.fy * p[:, 1] * scale + self.cy])

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays (N, 3) in the optical frame through pixels (N, 2)."""
        uv = np.atleast_2d(np.asarray(pixels, float))
        x = (uv[:, 0] - self.cx) / self.fx
        y = (uv[:, 1] - self.cy) / self.fy
        theta_d = np.hypot(x, y)
        theta = _undistorted_angle(theta_d, self.k)
        phi = np.arctan2(y, x)
        sin = np.sin(theta)
        return np.column_stack([sin * np.cos(phi), sin * np.sin(phi), np.cos(theta)])


def _distorted_angle(theta: np.ndarray, k: tuple[float, ...]) -> np.ndarray:
    t2 = theta * theta
    return theta * (1 + t2 * (k[0] + t2 * (k[1] + t2 * (k[2] + t2 * k[3]))))


def _undistorted_angle(theta_d: np.ndarray, k: tuple[float, ...]) -> np.ndarray:
    """theta with _distorted_angle(theta) = theta_d, by Newton's method (monotone for these lenses)."""
    theta = np.array(theta_d, float)
    for _ in range(30):
        t2 = theta * theta
        f = _distorted_angle(theta, k) - theta_d
        df = 1 + t2 * (3 * k[0] + t2 * (5 * k[1] + t2 * (7 * k[2] + t2 * 9 * k[3])))
        step = f / df
        theta = theta - step
        if np.all(np.abs(step) < 1e-15):
            break
    return theta


class CameraFrames(NamedTuple):
    """One fisheye exposure: colour (H, W, 3) uint8, radial depth (H, W) float32 [m] or None,
    geom ids (H, W) int32 (-1 where no geom) or None."""

    rgb: np.ndarray
    depth: np.ndarray | None
    segmentation: np.ndarray | None


class Camera(Protocol):
    """A camera of a MuJoCo model with an optical frame (z forward, x right, y down) and an image.

    FisheyeCamera and PinholeCamera fit it; ground truth, renderers and videos take any Camera.
    """

    width: int
    height: int
    max_view_angle_rad: float  # rays further than this from the optical axis never reach the image [rad]

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (N, 2) of points (N, 3) in the optical frame."""
        ...

    def world_to_optical(self, data: mujoco.MjData, points_world: np.ndarray) -> np.ndarray:
        """Points (N, 3) from world coordinates into the optical frame."""
        ...

    def render_frames(self, data: mujoco.MjData, depth: bool = True, segmentation: bool = True) -> CameraFrames:
        """Colour, and optionally radial depth [m] and geom ids (-1: none)."""
        ...

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """Colour image (H, W, 3) uint8."""
        ...

    def close(self) -> None:
        """Release the GL context."""
        ...


class _CubeAtlasRenderer:
    """Renders cube faces side by side into one off-screen buffer, one read-back per pass."""

    def __init__(self, model: mujoco.MjModel, face_px: int, faces: int, quality: str) -> None:
        self.model, self.n, self.faces = model, face_px, faces
        width = face_px * faces
        prepare_model(model, width, face_px, quality)
        self.gl: mujoco.GLContext | None = mujoco.GLContext(width, face_px)
        self.gl.make_current()
        self.context = mujoco.MjrContext(model, mujoco.mjtFontScale.mjFONTSCALE_150)
        mujoco.mjr_setBuffer(mujoco.mjtFramebuffer.mjFB_OFFSCREEN, self.context)
        self.scene = mujoco.MjvScene(model, maxgeom=10000)
        set_scene_quality(self.scene.flags, quality)
        self.option, self.perturb, self.free_camera = mujoco.MjvOption(), mujoco.MjvPerturb(), mujoco.MjvCamera()
        self.rect = mujoco.MjrRect(0, 0, width, face_px)

    def render(
        self, data: mujoco.MjData, position: np.ndarray, frames: list[np.ndarray], depth: bool, segmentation: bool
    ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray | None]:
        """Atlases (n, n * faces, ...): colour, depth along each face's axis [m], geom ids."""
        if self.gl is None:
            raise RuntimeError("fisheye camera: render after close()")
        self.gl.make_current()
        mujoco.mjv_updateScene(
            self.model, data, self.option, self.perturb, self.free_camera, mujoco.mjtCatBit.mjCAT_ALL, self.scene
        )
        rgb = np.empty((self.n, self.n * self.faces, 3), np.uint8)
        z_buffer = np.empty((self.n, self.n * self.faces), np.float32) if depth else None
        self._draw(position, frames)
        mujoco.mjr_readPixels(rgb, z_buffer, self.rect, self.context)
        metric = self._metric_depth(z_buffer[::-1]) if z_buffer is not None else None
        ids = None
        if segmentation:
            flags = self.scene.flags
            flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = True
            try:
                self._draw(position, frames)
                colours = np.empty_like(rgb)
                mujoco.mjr_readPixels(colours, None, self.rect, self.context)
            finally:
                flags[mujoco.mjtRndFlag.mjRND_SEGMENT] = flags[mujoco.mjtRndFlag.mjRND_IDCOLOR] = False
            ids = self._geom_ids(colours[::-1])
        return rgb[::-1], metric, ids

    def _draw(self, position: np.ndarray, frames: list[np.ndarray]) -> None:
        near = self.model.vis.map.znear * self.model.stat.extent
        far = self.model.vis.map.zfar * self.model.stat.extent
        for k, frame in enumerate(frames):
            for cam in self.scene.camera:
                cam.pos, cam.forward, cam.up = position, frame[:, 2], -frame[:, 1]
                cam.frustum_near, cam.frustum_far, cam.frustum_center = near, far, 0.0
                cam.frustum_width = cam.frustum_top = near * _FACE_PAD
                cam.frustum_bottom = -near * _FACE_PAD
                cam.orthographic = 0
            mujoco.mjr_render(mujoco.MjrRect(k * self.n, 0, self.n, self.n), self.scene, self.context)

    def _metric_depth(self, z_buffer: np.ndarray) -> np.ndarray:
        """OpenGL window depth in [0, 1] (perspective) to distance along the view axis [m]."""
        extent = self.model.stat.extent
        near = self.model.vis.map.znear * extent
        far = self.model.vis.map.zfar * extent
        return (near * far / (far - z_buffer.astype(np.float64) * (far - near))).astype(np.float32)

    def _geom_ids(self, colours: np.ndarray) -> np.ndarray:
        """Segmentation colours to geom ids, -1 for the background and non-geom objects."""
        segment = (
            colours[..., 0].astype(np.int64)
            + (colours[..., 1].astype(np.int64) << 8)
            + (colours[..., 2].astype(np.int64) << 16)
        )
        lookup = np.full(self.scene.ngeom + 1, -1, np.int32)
        for g in self.scene.geoms[: self.scene.ngeom]:
            if g.segid >= 0 and g.objtype == mujoco.mjtObj.mjOBJ_GEOM:
                lookup[g.segid + 1] = g.objid
        return lookup[np.clip(segment, 0, len(lookup) - 1)]

    def close(self) -> None:
        """Free the MuJoCo context with its own GL context current (freed under another one, it deletes that
        one's buffers: a camera dropped while another renders corrupted the other's images), then the GL
        context; again, or when the camera is garbage-collected, nothing."""
        if self.gl is None:
            return
        self.gl.make_current()
        self.context.free()
        self.gl.free()
        self.gl = None

    def __del__(self, finalizing=sys.is_finalizing) -> None:  # bound now: at exit the module globals are gone
        if not finalizing():  # at exit the EGL bindings are gone too; the process frees everything
            self.close()


class PinholeCamera:
    """A MuJoCo camera (e.g. ARI's `head_front_camera`) with the fisheye's interface: project, render_frames.

    Its optical frame is the MuJoCo camera turned half a turn about x (z forward, x right, y down).
    Depth is radial [m], like the fisheye's. Pixel coordinates, as everywhere here (OpenCV's
    convention): pixel (i, j) has its centre at (i, j).
    """

    def __init__(self, model: mujoco.MjModel, camera: str, width: int = 640, height: int = 480, quality: str = "fast"):
        self.model = model
        self.camera_id = named(model, mujoco.mjtObj.mjOBJ_CAMERA, camera)
        prepare_model(model, width, height, quality)
        self.width, self.height = width, height
        self.max_view_angle_rad = np.radians(89.0)  # a pinhole images only what lies in front of it
        fovy = np.radians(model.cam_fovy[self.camera_id])
        self.fy = (height / 2) / np.tan(fovy / 2)
        self.fx = self.fy
        self.cx, self.cy = (width - 1) / 2, (height - 1) / 2  # pixel centres at integer coordinates
        self._renderer = mujoco.Renderer(model, height, width)
        set_scene_quality(self._renderer.scene.flags, quality)
        u, v = np.meshgrid(np.arange(width), np.arange(height))
        self._ray_scale = np.sqrt(1 + ((u - self.cx) / self.fx) ** 2 + ((v - self.cy) / self.fy) ** 2).astype(
            np.float32
        )

    def intrinsics(self) -> np.ndarray:
        """K (3, 3) [px]."""
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (N, 2) of optical-frame points (N, 3); points behind the camera get NaN."""
        p = np.atleast_2d(np.asarray(points, float))
        z = np.where(p[:, 2] > 1e-9, p[:, 2], np.nan)
        return np.column_stack([self.fx * p[:, 0] / z + self.cx, self.fy * p[:, 1] / z + self.cy])

    def world_to_optical(self, data: mujoco.MjData, points_world: np.ndarray) -> np.ndarray:
        """Points (N, 3) from world coordinates into the optical frame."""
        rotation = data.cam_xmat[self.camera_id].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        return (np.atleast_2d(points_world) - data.cam_xpos[self.camera_id]) @ rotation

    def render_frames(self, data: mujoco.MjData, depth: bool = True, segmentation: bool = True) -> CameraFrames:
        """Colour, and optionally radial depth [m] and geom ids, like FisheyeCamera.render_frames."""
        renderer = self._renderer
        renderer.update_scene(data, self.camera_id)
        rgb = renderer.render().copy()
        radial = ids = None
        if depth:
            renderer.enable_depth_rendering()
            radial = renderer.render() * self._ray_scale
            renderer.disable_depth_rendering()
        if segmentation:
            renderer.enable_segmentation_rendering()
            seen = renderer.render()
            renderer.disable_segmentation_rendering()
            ids = np.where(seen[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seen[..., 0], -1).astype(np.int32)
        return CameraFrames(rgb, radial, ids)

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """Colour image (H, W, 3) uint8."""
        return self.render_frames(data, depth=False, segmentation=False).rgb

    def close(self) -> None:
        """Release the GL context."""
        self._renderer.close()


class FisheyeCamera:
    """ARI's torso fisheye at a site of any MuJoCo model (optical frame: z forward, x right, y down).

    Rendering takes MjData after kinematics (e.g. after mj_step or mj_forward). Segmentation gives
    MuJoCo geom ids, -1 where no geom is seen.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        site: str = "front_fisheye_camera",
        width: int = 800,
        height: int = 448,
        lens: KannalaBrandtLens | None = None,
        face_px: int | None = None,
        quality: str = "fast",
    ) -> None:
        self.model = model
        self.site_id = named(model, mujoco.mjtObj.mjOBJ_SITE, site)
        prepare_model(model, width, height, quality)
        self.lens = lens or KannalaBrandtLens.vendor_default(width, height)
        if (self.lens.width, self.lens.height) != (width, height):
            raise ConfigError(f"lens is for {self.lens.width}x{self.lens.height}, camera is {width}x{height}")
        self.width, self.height = width, height
        self.max_view_angle_rad = np.radians(120.0)  # past the 180 deg lens's 90 deg, with the cube's margin
        # Face resolution: 1.6 px per fisheye pixel at the image centre (a face pixel spans 2 / n in tan).
        self.face_px = int(face_px or np.clip(round(1.6 * self.lens.fx), 64, 2048))
        self._build_maps()
        self._atlas = _CubeAtlasRenderer(model, self.face_px, len(self.faces), quality)

    def intrinsics(self) -> tuple[np.ndarray, np.ndarray]:
        """(K, D) in OpenCV's fisheye convention."""
        return self.lens.intrinsics()

    def project(self, points: np.ndarray) -> np.ndarray:
        """Pixels (N, 2) of points (N, 3) given in the optical frame."""
        return self.lens.project(points)

    def unproject(self, pixels: np.ndarray) -> np.ndarray:
        """Unit rays (N, 3) in the optical frame."""
        return self.lens.unproject(pixels)

    def world_to_optical(self, data: mujoco.MjData, points_world: np.ndarray) -> np.ndarray:
        """Points (N, 3) from world coordinates into the camera's optical frame."""
        rotation = data.site_xmat[self.site_id].reshape(3, 3)
        return (np.atleast_2d(points_world) - data.site_xpos[self.site_id]) @ rotation

    def _build_maps(self) -> None:
        """Which cube face each output pixel samples, and where: remap maps into a horizontal face atlas."""
        u, v = np.meshgrid(np.arange(self.width) + 0.0, np.arange(self.height) + 0.0)
        rays = self.lens.unproject(np.column_stack([u.ravel(), v.ravel()]))
        names = list(_FACES)
        along = np.stack([rays @ _FACES[n][:, 2] for n in names], axis=1)  # component along each face's axis
        face = np.argmax(along, axis=1)
        self.faces = [names[i] for i in sorted(set(face.tolist()))]
        slot = {name: k for k, name in enumerate(self.faces)}
        n = self.face_px
        map_x = np.empty(len(rays), np.float32)
        map_y = np.empty(len(rays), np.float32)
        ray_scale = np.empty(len(rays))
        for i, name in enumerate(names):
            mask = face == i
            if not mask.any():
                continue
            local = rays[mask] @ _FACES[name]  # the ray in the face camera's optical frame
            x, y = local[:, 0] / local[:, 2], local[:, 1] / local[:, 2]
            map_x[mask] = slot[name] * n + (x / _FACE_PAD + 1) * n / 2 - 0.5
            map_y[mask] = (y / _FACE_PAD + 1) * n / 2 - 0.5
            ray_scale[mask] = np.sqrt(1 + x * x + y * y)  # radial distance per unit depth along the face axis
        self._map_x = map_x.reshape(self.height, self.width)
        self._map_y = map_y.reshape(self.height, self.width)
        self._ray_scale = ray_scale.reshape(self.height, self.width).astype(np.float32)

    def render_frames(self, data: mujoco.MjData, depth: bool = True, segmentation: bool = True) -> CameraFrames:
        """Colour, and optionally radial depth and segmentation, from one set of face renders."""
        rotation = data.site_xmat[self.site_id].reshape(3, 3)
        frames = [rotation @ _FACES[name] for name in self.faces]
        rgb, axial, ids = self._atlas.render(data, data.site_xpos[self.site_id].copy(), frames, depth, segmentation)

        def remap(image: np.ndarray, interpolation: int) -> np.ndarray:
            return cv2.remap(image, self._map_x, self._map_y, interpolation, borderMode=cv2.BORDER_REPLICATE)

        return CameraFrames(
            remap(rgb, cv2.INTER_LINEAR),
            remap(axial, cv2.INTER_NEAREST) * self._ray_scale if axial is not None else None,
            remap(ids.astype(np.float32), cv2.INTER_NEAREST).astype(np.int32) if ids is not None else None,
        )

    def render(self, data: mujoco.MjData) -> np.ndarray:
        """Colour image (H, W, 3) uint8."""
        return self.render_frames(data, depth=False, segmentation=False).rgb

    def close(self) -> None:
        """Release the GL context."""
        self._atlas.close()
