"""What crosses between a world and whatever drives it: the command (:class:`Action`) and what is sensed
(:class:`Proprio`, :class:`Observation`).

Plain data with no simulator behind it, so skills, controller rules and perception can import these types
without importing the live world (:mod:`brickcraft.sim.world`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brickcraft.sim.camera import Frame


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
    """What one control cycle observes: rendered views by name and proprioception."""

    frames: dict[str, Frame]
    proprio: Proprio
    t: int
