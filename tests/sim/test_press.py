"""The insertion-press check the evaluation-set generator uses."""

from brickcraft.bricks.model import Brick, Structure
from brickcraft.sim.press import PressChecker


def test_press_breaks_a_long_cantilever_but_not_a_stack():
    lever = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)), Brick.make("b", "duplo_2x4", (1, 0, 1)),
                       Brick.make("c", "duplo_2x2", (3, 0, 2))), (24, 24))  # c sits 2 studs past b's support
    stack = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)), Brick.make("b", "duplo_2x2", (0, 0, 1))), (24, 24))
    with PressChecker(force_n=10.0) as press:
        assert not press(lever, "c")
        assert press(stack, "b")  # the same checker is reusable: bricks are rebuilt per call
    with PressChecker(force_n=2.0) as light:
        assert light(lever, "c")
