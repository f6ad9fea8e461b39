"""Guarded moves (``Action.max_push_n``): the arm's controller stops a descent that pushes too hard."""

import numpy as np

from brickcraft.bricks.library import DUPLO_PITCH_M
from brickcraft.bricks.model import Brick
from brickcraft.execution.trial import hold_in_hand
from brickcraft.sim.privileged import Privileged
from brickcraft.sim.world import Action, World


def _press_on_studs(max_push_n: float) -> tuple[float, float]:
    """Hold a brick half a stud off its grid pose (it cannot click in) and command it 2 cm into the studs.

    Returns (largest support force over the cycles in N, final EE height in m).
    """
    w = World()
    try:
        hold_in_hand(Privileged(w), Brick.make("t", "duplo_2x2", (6, 6, 0)), height_m=0.006)
        w.settle(2)
        start, yaw = w._last_target
        start = np.asarray(start) + np.array([DUPLO_PITCH_M / 2, 0.0, 0.0])
        peak = 0.0
        for i in range(1, 13):
            w.step(Action(start - np.array([0.0, 0.0, 0.002 * i]), yaw, 1.0, max_push_n=max_push_n))
            peak = max(peak, w.support_force_n())
        return peak, float(w.robot.ee_pose()[0][2])
    finally:
        w.close()


def test_guarded_move_bounds_the_push_and_stops_higher():
    free_peak, free_z = _press_on_studs(0.0)
    guarded_peak, guarded_z = _press_on_studs(8.0)
    assert free_peak > 30.0  # the stiff position controller drives the brick into the studs
    assert guarded_peak < 0.5 * free_peak
    assert guarded_z > free_z + 0.001


def test_support_force_is_zero_in_free_air(world):
    hold_in_hand(Privileged(world), Brick.make("t", "duplo_2x2", (6, 6, 0)), height_m=0.05)
    world.settle(2)
    assert world.support_force_n() < 1e-6
