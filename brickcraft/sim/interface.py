"""What crosses between a world and whatever drives it: the command (:class:`Action`), what is sensed
(:class:`Proprio`, :class:`Observation`) and what a skill knows of its step (:class:`StepContext`,
:class:`Calibration`).

Plain data with no simulator behind it, so skills, controller rules and perception can import these types
without importing the live world (:mod:`brickcraft.sim.world`). This is the observation contract: a policy, a
skill, a controller rule or a perception stage gets an :class:`Observation` and a :class:`StepContext`, never the
world; oracle parts get an explicit :class:`~brickcraft.sim.privileged.Privileged` handle besides.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from brickcraft.sim.camera import CameraModel, Frame


@dataclass
class Action:
    """One 10 Hz command: absolute EE target (world frame) and gripper.

    Attributes:
        pos_m: grasp-point target float[3] (world, metres).
        yaw_rad: tool yaw about world z (0: fingers close along world y).
        gripper: 0 = open .. 1 = closed.
        max_push_n: guarded move (0 = off): while something is held and ``World.support_force_n`` (what the held
            brick and the hand rest on pushes back with) exceeds this, checked at every IK update of the cycle,
            the descent holds at the current height (backing off a little) for the rest of the cycle -- the
            force-limited Cartesian move of a real arm, at physics rate instead of the 10 Hz of the policy.
    """

    pos_m: np.ndarray
    yaw_rad: float
    gripper: float
    max_push_n: float = 0.0

    @staticmethod
    def from_delta(proprio: Proprio, dpos_m, dyaw_rad: float, gripper: float, yaw_rad: float) -> Action:
        """An absolute action from a delta on the current EE position and a given current yaw."""
        return Action(np.asarray(proprio.ee_pos_m) + np.asarray(dpos_m), yaw_rad + dyaw_rad, gripper)

    def as_array(self) -> np.ndarray:
        """float[5]: x, y, z, yaw, gripper."""
        return np.array([*np.asarray(self.pos_m, dtype=float), self.yaw_rad, self.gripper])


@dataclass
class Proprio:
    """Proprioception.

    Attributes:
        ee_pos_m: float[3] grasp point.
        ee_quat: float[4] xyzw.
        gripper_opening_m: distance between the pads.
        wrist_force_n: float[3] external force on the hand (world axes), minus the hand's and held brick's weight.
    """

    ee_pos_m: np.ndarray
    ee_quat: np.ndarray
    gripper_opening_m: float
    wrist_force_n: np.ndarray

    def as_array(self) -> np.ndarray:
        """float[11]: ee_pos_m, ee_quat, gripper_opening_m, wrist_force_n."""
        return np.concatenate([self.ee_pos_m, self.ee_quat, [self.gripper_opening_m], self.wrist_force_n])


@dataclass
class Observation:
    """What one control cycle observes.

    Attributes:
        frames: rendered views by name (RGB and depth as rendered; a frame's ``seg`` buffer is PRIVILEGED and
            read only by oracle parts).
        proprio: proprioception with named fields, the wrist force reading among them.
        t: physics steps run so far (time).
        commanded: the controller's last commanded ``(pos_m, yaw_rad)`` (the arm's own command, known to any
            controller), None before the first command.
        manual: the situated manual (:class:`~brickcraft.perception.types.SituatedManual`) that the loop's
            perception produced for this frame, None where no perception runs.
    """

    frames: dict[str, Frame]
    proprio: Proprio
    t: int
    commanded: tuple[np.ndarray, float] | None = None
    manual: Any = None


@dataclass(frozen=True)
class Calibration:
    """Fixed calibration a skill may use: the nominal cameras, the baseplate pose, the table and the control rate.

    Attributes:
        workspace_camera: nominal workspace camera (intrinsics and extrinsics; a trial's jittered camera is not
            known to the robot).
        plate_origin_m: float[3] world position of the baseplate's stud-grid origin (its top surface).
        table_height_m: height of the table top.
        control_hz: control cycles per second.
        pick_camera: the nominal top-down pick-area camera (None without a pick area; issue #16).
        pick_area_m: the pick area (x_min, x_max, y_min, y_max) on the table, None without one.
        wrist_cam_offset_m: the hand camera's offset in the tool frame (hand-eye calibration).
        wrist_fov_deg: the hand camera's vertical field of view.
        gripper_max_opening_m, gripper_pad_offset_m: the gripper's command-to-opening map (pad gap =
            (1 - command) * max opening + 2 * pad offset).
    """

    workspace_camera: CameraModel
    plate_origin_m: tuple[float, float, float]
    table_height_m: float
    control_hz: float
    pick_camera: CameraModel | None = None
    pick_area_m: tuple[float, float, float, float] | None = None
    wrist_cam_offset_m: tuple[float, float, float] = (0.06, 0.0, -0.10)
    wrist_fov_deg: float = 70.0
    gripper_max_opening_m: float = 0.08
    gripper_pad_offset_m: float = -0.0045

    def gripper_command(self, opening_m: float) -> float:
        """The gripper command (0 open .. 1 closed) whose pads stand ``opening_m`` apart."""
        c = 1.0 - (opening_m - 2 * self.gripper_pad_offset_m) / self.gripper_max_opening_m
        return float(min(1.0, max(0.0, c)))


@dataclass
class StepContext:
    """What a skill knows of its plan step: the step's symbols and fixed calibration.

    Attributes:
        step: the plan step (``PlanStep``: ``tgt``, ``ref``, ``tau``, ``before``, ``after``, design frame).
        calibration: the fixed calibration.
        render_expected: lazy renderer of the expected state from the nominal camera, ``(width, height) ->
            VisualReference`` (None where nothing can render it).
    """

    step: Any
    calibration: Calibration
    render_expected: Callable[[int, int], Any] | None = field(default=None, repr=False)

    @property
    def tau(self) -> Any:
        """The step's task encoding (None for the first brick)."""
        return self.step.tau

    @property
    def target(self) -> Any:
        """The target brick (type, colour, designed pose in the design frame)."""
        return self.step.tgt

    @property
    def reference(self) -> Any:
        """The reference brick (None for the first brick)."""
        return self.step.ref

    @property
    def layer(self) -> int:
        """The designed layer of the target."""
        return int(self.step.tgt.pos[2])

    @property
    def grasp_axis(self) -> str | None:
        """The grasp axis the plan chose (``x`` / ``y``), None when the plan has none."""
        return getattr(self.step, "grasp_axis", None)

    def expected(self, width: int, height: int) -> Any:
        """The rendered expected state of the step at ``width`` x ``height`` (raises when none can be rendered)."""
        if self.render_expected is None:
            raise RuntimeError(f"step {getattr(self.step, 'step_id', '?')}: no expected-state renderer given")
        return self.render_expected(width, height)
