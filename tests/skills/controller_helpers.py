"""Small builders for the controller-rule tests: a proprio view, a command, a state, a step."""

from __future__ import annotations

import numpy as np

from brickcraft.sim.world import Action
from brickcraft.skills.controller import ControllerState, RuleContext
from brickcraft.skills.proprio import PROPRIO_SLICES, RAW_PROPRIO_DIM, ProprioView

EE = np.array([0.4, 0.0, 0.1])


def proprio(z: float = 0.1, fz: float = 0.0, opening: float = 0.03, xy=(0.4, 0.0)) -> ProprioView:
    """A one-step proprio view: EE at (x, y, z), tool pointing down, finger opening, wrist force (0, 0, fz)."""
    raw = np.zeros(RAW_PROPRIO_DIM)
    raw[PROPRIO_SLICES["ee_pos_m"]] = [xy[0], xy[1], z]
    raw[PROPRIO_SLICES["ee_quat_xyzw"]] = [1.0, 0.0, 0.0, 0.0]
    raw[PROPRIO_SLICES["gripper_opening_m"]] = opening
    raw[PROPRIO_SLICES["wrist_force_n"]] = [0.0, 0.0, fz]
    return ProprioView(raw)


def command(z: float = 0.1, gripper: float = 1.0, xy=(0.4, 0.0)) -> Action:
    """A network command to (x, y, z) with yaw 0."""
    return Action(np.array([xy[0], xy[1], z], dtype=float), 0.0, gripper)


def state(**kw) -> ControllerState:
    """A fresh skill execution's state (``phase`` approach), with fields overridden by ``kw``."""
    st = ControllerState(phase="approach")
    for k, v in kw.items():
        setattr(st, k, v)
    return st


def stack_step():
    """A plan step whose target is a 2x2 Duplo at layer 4 (only ``tgt`` is read by the rules)."""
    from brickcraft.bricks.library import get_brick_type
    from brickcraft.bricks.model import Brick

    tgt = Brick("t", get_brick_type("duplo_2x2"), (3, 1, 4), 0)
    return type("Step", (), {"tgt": tgt})()


def context() -> RuleContext:
    return RuleContext(stack_step())
