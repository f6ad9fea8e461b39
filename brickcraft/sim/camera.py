"""Pinhole camera model with PyBullet matrix conventions, frames, and the nominal workspace camera.

Matrices are 16-float column-major lists as ``pybullet.computeViewMatrix`` /
``computeProjectionMatrixFOV`` return them (OpenGL: the camera looks down its -z axis).
This module never creates a world; :meth:`CameraModel.render` only needs a client id.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS, PLATE_ORIGIN_M


@dataclass(frozen=True)
class Lighting:
    """Light of PyBullet's renderer: direction (towards the light), colour, and shading coefficients."""

    direction: tuple[float, float, float] = (0.4, -0.6, 1.0)
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    ambient: float = 0.6
    diffuse: float = 0.5
    specular: float = 0.05

    def kwargs(self) -> dict:
        """Keyword arguments of ``pybullet.getCameraImage``."""
        return dict(lightDirection=list(self.direction), lightColor=list(self.color),
                    lightAmbientCoeff=self.ambient, lightDiffuseCoeff=self.diffuse,
                    lightSpecularCoeff=self.specular, shadow=0)


#: where PyBullet's tiny renderer samples pixel (i, j) in :meth:`CameraModel.project`'s (u, v): at (j, i + 1), not at
#: the pixel centre (j + 0.5, i + 0.5). Measured on renders of bricks at known poses (issue #16): back-projecting
#: at (j, i + 1) through an exact camera gives 0.1 mm mean error; at the centre, a one-pixel-diagonal bias (1.1 mm
#: at the wrist camera's close look, 1.7 mm across and ~4 mm along the workspace camera's view at its structure).
RENDER_PIXEL_UV = (0.0, 1.0)


@dataclass(frozen=True)
class CameraModel:
    """A pinhole camera.

    Attributes:
        eye_m: camera position float[3] (world, metres).
        target_m: point looked at float[3].
        up: up vector float[3].
        fov_deg: vertical field of view.
        width, height: image size in pixels.
        near_m, far_m: clip planes.
    """

    eye_m: tuple[float, float, float]
    target_m: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov_deg: float = 45.0
    width: int = 96
    height: int = 96
    near_m: float = 0.01
    far_m: float = 2.0

    def __post_init__(self) -> None:
        for name in ("eye_m", "target_m", "up"):
            object.__setattr__(self, name, tuple(float(v) for v in np.asarray(getattr(self, name)).reshape(3)))
        if np.allclose(self.eye_m, self.target_m):
            raise ValueError("CameraModel: eye_m and target_m coincide")

    # --- matrices -------------------------------------------------------------------------------------------
    def view_4x4(self) -> np.ndarray:
        """World-to-camera matrix float[4,4] (OpenGL look-at)."""
        eye, tgt, up = (np.asarray(v, dtype=float) for v in (self.eye_m, self.target_m, self.up))
        f = tgt - eye
        f /= np.linalg.norm(f)
        s = np.cross(f, up)
        if np.linalg.norm(s) < 1e-9:
            raise ValueError("CameraModel: up vector is parallel to the viewing direction")
        s /= np.linalg.norm(s)
        u = np.cross(s, f)
        m = np.eye(4)
        m[0, :3], m[1, :3], m[2, :3] = s, u, -f
        m[:3, 3] = -m[:3, :3] @ eye
        return m

    def projection_4x4(self) -> np.ndarray:
        """Camera-to-clip matrix float[4,4] (OpenGL perspective)."""
        aspect = self.width / self.height
        t = 1.0 / math.tan(math.radians(self.fov_deg) / 2.0)
        n, f = self.near_m, self.far_m
        m = np.zeros((4, 4))
        m[0, 0], m[1, 1] = t / aspect, t
        m[2, 2], m[2, 3] = (f + n) / (n - f), 2 * f * n / (n - f)
        m[3, 2] = -1.0
        return m

    def view_matrix(self) -> list[float]:
        """16 floats, column-major, as ``pybullet.computeViewMatrix``."""
        return [float(v) for v in self.view_4x4().T.reshape(-1)]

    def projection_matrix(self) -> list[float]:
        """16 floats, column-major, as ``pybullet.computeProjectionMatrixFOV``."""
        return [float(v) for v in self.projection_4x4().T.reshape(-1)]

    def intrinsics(self) -> np.ndarray:
        """Pixel intrinsics K float[3,3] (u right, v down, origin at the top-left pixel corner)."""
        fy = self.height / 2.0 / math.tan(math.radians(self.fov_deg) / 2.0)
        return np.array([[fy, 0.0, self.width / 2.0], [0.0, fy, self.height / 2.0], [0.0, 0.0, 1.0]])

    # --- projection -----------------------------------------------------------------------------------------
    def project(self, points_m: np.ndarray) -> np.ndarray:
        """Project world points float[N,3] to pixel coordinates float[N,2] (u right, v down, continuous).

        Pixel (i, j) of a rendered image covers u in [j, j+1), v in [i, i+1).
        """
        pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
        hom = np.concatenate([pts, np.ones((len(pts), 1))], axis=1)
        clip = (self.projection_4x4() @ self.view_4x4() @ hom.T).T
        w = clip[:, 3:4]
        w = np.where(np.abs(w) < 1e-12, 1e-12, w)
        ndc = clip[:, :3] / w
        u = (ndc[:, 0] + 1.0) / 2.0 * self.width
        v = (1.0 - ndc[:, 1]) / 2.0 * self.height
        return np.stack([u, v], axis=1)

    def depth_of(self, points_m: np.ndarray) -> np.ndarray:
        """Distance float[N] of world points along the camera's viewing axis (metres)."""
        pts = np.asarray(points_m, dtype=float).reshape(-1, 3)
        cam = (self.view_4x4() @ np.concatenate([pts, np.ones((len(pts), 1))], axis=1).T).T
        return -cam[:, 2]

    # --- rendering ------------------------------------------------------------------------------------------
    def render(self, client_id: int, renderer: int | None = None, lighting: Lighting | None = None) -> "Frame":
        """Render RGB, metric depth and body-id segmentation from a PyBullet client.

        Args:
            client_id: PyBullet physics client id.
            renderer: ``pybullet.ER_TINY_RENDERER`` (default) or ``ER_BULLET_HARDWARE_OPENGL``.
            lighting: light settings (default :class:`Lighting`).
        """
        import pybullet as p

        renderer = p.ER_TINY_RENDERER if renderer is None else renderer
        light = (lighting or Lighting()).kwargs() if renderer == p.ER_TINY_RENDERER else {}
        _, _, rgba, depth_buf, seg = p.getCameraImage(
            self.width, self.height, self.view_matrix(), self.projection_matrix(), renderer=renderer,
            physicsClientId=client_id, **light)
        rgba = np.asarray(rgba, dtype=np.uint8).reshape(self.height, self.width, 4)
        d = np.asarray(depth_buf, dtype=np.float32).reshape(self.height, self.width)
        n, f = self.near_m, self.far_m
        depth_m = (f * n / (f - (f - n) * d)).astype(np.float32)
        seg = np.asarray(seg, dtype=np.int32).reshape(self.height, self.width)
        return Frame(rgb=np.ascontiguousarray(rgba[:, :, :3]), depth_m=depth_m, seg=seg, camera=self)

    # --- variants -------------------------------------------------------------------------------------------
    def resized(self, width: int, height: int) -> "CameraModel":
        """The same camera at another resolution."""
        return replace(self, width=int(width), height=int(height))

    def jittered(self, rng: np.random.Generator, pos_mm: float = 5.0, ang_deg: float = 2.0) -> "CameraModel":
        """A randomly perturbed copy: eye moved uniformly within ``pos_mm`` per axis, view direction turned by
        up to ``ang_deg`` about two axes (the target moves accordingly).
        """
        eye = np.asarray(self.eye_m)
        tgt = np.asarray(self.target_m)
        d = tgt - eye
        dist = np.linalg.norm(d)
        f = d / dist
        s = np.cross(f, self.up)
        s /= np.linalg.norm(s)
        u = np.cross(s, f)
        a, b = np.radians(rng.uniform(-ang_deg, ang_deg, size=2))
        f2 = f + math.tan(a) * s + math.tan(b) * u
        f2 /= np.linalg.norm(f2)
        eye2 = eye + rng.uniform(-pos_mm, pos_mm, size=3) / 1000.0
        return replace(self, eye_m=tuple(eye2), target_m=tuple(eye2 + f2 * dist))


@dataclass
class Frame:
    """One rendered view.

    Attributes:
        rgb: uint8[H,W,3].
        depth_m: float32[H,W] distance along the viewing axis (metres; far plane where nothing is hit).
        seg: int32[H,W] PyBullet body unique ids (-1 = background).
        camera: the camera that took it.
    """

    rgb: np.ndarray
    depth_m: np.ndarray
    seg: np.ndarray
    camera: CameraModel = field(repr=False)

    def mask_of(self, body_ids) -> np.ndarray:
        """bool[H,W]: pixels showing any of ``body_ids``."""
        return np.isin(self.seg, np.asarray(list(body_ids), dtype=np.int32))


#: Default structure centre: a 2-layer-high single row of 8 studs at the nominal placement.
DEFAULT_STRUCTURE_CENTER_M = tuple(PLATE_ORIGIN_M + np.array(
    [(NOMINAL_OFFSET_STUDS[0] + 4) * 0.016, (NOMINAL_OFFSET_STUDS[1] + 1) * 0.016, 2 * 0.0192]))


def nominal_workspace_camera(width: int = 96, height: int = 96,
                             structure_center_m=DEFAULT_STRUCTURE_CENTER_M,
                             distance_m: float = 0.40, elevation_deg: float = 25.0,
                             fov_deg: float = 45.0) -> CameraModel:
    """The table-side camera on the -y side, looking at the structure centre.

    At the defaults the view is ~0.33 m wide at the structure, so a 0.15-0.25 m wide single row
    fills about half to three quarters of a 96-px image.
    """
    c = np.asarray(structure_center_m, dtype=float)
    el = math.radians(elevation_deg)
    eye = c + distance_m * np.array([0.0, -math.cos(el), math.sin(el)])
    return CameraModel(eye_m=tuple(eye), target_m=tuple(c), up=(0.0, 0.0, 1.0), fov_deg=fov_deg,
                       width=width, height=height, near_m=0.02, far_m=2.0)


def quat_matrix(quat_xyzw) -> np.ndarray:
    """Rotation matrix float[3,3] of a unit quaternion (x, y, z, w)."""
    x, y, z, w = (float(v) for v in quat_xyzw)
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def wrist_camera_model(ee_pos_m, ee_quat_xyzw, offset_m, fov_deg: float, size: int) -> CameraModel:
    """The hand camera at an end-effector pose: ``offset_m`` (tool frame) behind the fingers, looking along the
    tool axis at a point 0.10 m ahead, its image up along the tool x axis. A fixed hand-eye calibration: the robot
    knows it from its proprioception (the pose) and its build (offset, field of view)."""
    pos = np.asarray(ee_pos_m, dtype=float)
    rot = quat_matrix(ee_quat_xyzw)
    eye = pos + rot @ np.asarray(offset_m, dtype=float)
    tgt = pos + rot @ np.array([0.0, 0.0, 0.10])
    return CameraModel(eye_m=tuple(eye), target_m=tuple(tgt), up=tuple(rot[:, 0]), fov_deg=fov_deg,
                       width=size, height=size, near_m=0.01, far_m=1.5)
