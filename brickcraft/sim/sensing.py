"""Sensing: the cameras (workspace and wrist), proprioception and the wrist force reading.

This is what a real robot would observe. One exception to keep in mind: every rendered
:class:`~brickcraft.sim.camera.Frame` also carries ``seg``, PyBullet's body-id segmentation buffer, which is
PRIVILEGED (only oracle stages may read it; see :mod:`brickcraft.sim.truth`).
"""

from __future__ import annotations

import numpy as np

from brickcraft.sim.camera import CameraModel, Frame, Lighting, nominal_workspace_camera, wrist_camera_model
from brickcraft.sim.config import WorldConfig
from brickcraft.sim.grasp import Grasp
from brickcraft.sim.interface import Observation, Proprio
from brickcraft.sim.robot import RobotArm
from brickcraft.sim.scene import Scene


class Sensing:
    """Cameras and the arm's sensors of one world.

    Attributes:
        camera: the workspace camera (nominal until a trial sets a jittered one).
        pick_camera: the top-down camera over the pick area (issue #16; None until a pick area is set up).
        lighting: the light every view is rendered under.
    """

    def __init__(self, p, cid: int, cfg: WorldConfig, robot: RobotArm, scene: Scene, grasp: Grasp) -> None:
        self.p = p
        self.cid = cid
        self.cfg = cfg
        self.robot = robot
        self.scene = scene
        self.grasp = grasp
        self.camera: CameraModel = nominal_workspace_camera(cfg.workspace_size, cfg.workspace_size)
        self.pick_camera: CameraModel | None = None
        self.lighting = Lighting()
        # the wrist sensor reads the hand's weight at rest: calibrated once from the hand links' masses
        self._hand_mass = sum(p.getDynamicsInfo(robot.body, j, physicsClientId=cid)[0] for j in robot.spec.hand_links)
        self._renderer = p.ER_BULLET_HARDWARE_OPENGL if cfg.renderer == "opengl" else p.ER_TINY_RENDERER

    def proprio(self) -> Proprio:
        """Proprioception now (EE pose, pad gap, external wrist force)."""
        ee_pos, ee_q = self.robot.ee_pose()
        raw = self.robot.wrist_wrench()[:3]
        f_world = self.robot.hand_rotation() @ raw
        held = self.grasp.held
        load = self._hand_mass + (self.scene.brick_of[held].type.mass_kg if held is not None else 0.0)
        # the sensor reads the force the arm applies to the hand; at rest it balances the hand's weight
        ext = -(f_world - np.array([0.0, 0.0, load * 9.81])) - self.grasp.hold_force_n()
        return Proprio(ee_pos, ee_q, self.robot.opening_m(), ext)

    def wrist_camera(self, size: int | None = None) -> CameraModel:
        """The hand camera: behind the fingers, looking along the tool axis (``size`` px, default the config's)."""
        ee_pos, ee_q = self.robot.ee_pose()
        return wrist_camera_model(ee_pos, ee_q, self.robot.spec.wrist_cam_offset_m, self.cfg.wrist_fov_deg,
                                  int(size or self.cfg.wrist_size))

    def render(self, view: str = "workspace") -> Frame:
        """Render one view (the frame's ``seg`` buffer is privileged): ``workspace``, ``wrist``, ``workspace_hi``
        (the workspace camera at ``hi_factor`` x), ``wrist_hi`` (the wrist camera at 2 x) or ``pick`` (the
        pick-area camera)."""
        if view == "workspace":
            cam = self.camera
        elif view == "wrist":
            cam = self.wrist_camera()
        elif view == "workspace_hi":  # the same camera at hi_factor x the resolution (the zoom view's source)
            f = int(self.cfg.hi_factor)
            cam = self.camera.resized(self.camera.width * f, self.camera.height * f)
        elif view == "wrist_hi":  # the close look of the pick (issue #16)
            cam = self.wrist_camera(2 * self.cfg.wrist_size)
        elif view == "pick":
            if self.pick_camera is None:
                raise ValueError("view 'pick': this world has no pick area (set sensing.pick_camera)")
            cam = self.pick_camera
        else:
            raise ValueError(f"unknown view {view!r} (workspace, wrist, workspace_hi, wrist_hi, pick)")
        return cam.render(self.cid, self._renderer, self.lighting)

    def observe(self, t: int, views=("workspace", "wrist")) -> Observation:
        """Proprioception plus only the requested views, stamped with physics step ``t``."""
        return Observation({v: self.render(v) for v in views}, self.proprio(), t)
