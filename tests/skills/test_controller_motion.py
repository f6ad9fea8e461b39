"""Controller rules on the arm's motion: velocity limit, planned-contact slow zone, guarded move."""

from __future__ import annotations

import numpy as np
import pytest
from controller_helpers import EE, command, context, proprio, stack_step, state

from brickcraft.skills.controller import (GuardedMove, GuardedMoveConfig, SignalsConfig, SlowZone, SlowZoneConfig,
                                          VelocityLimit, VelocityLimitConfig, planned_contact_ee_z)


def test_velocity_limit_pulls_a_far_command_onto_the_sphere():
    rule = VelocityLimit(VelocityLimitConfig(max_step_m=0.01))
    a = command(z=0.1 - 0.025)
    rule.apply(a, proprio(z=0.1), state())
    assert np.allclose(a.pos_m, EE + [0, 0, -0.01]) and rule.count == 1  # a 25 mm jump becomes 10 mm
    a = command(z=0.1 - 0.004, xy=(0.403, 0.0))
    rule.apply(a, proprio(z=0.1), state())
    assert np.allclose(a.pos_m, [0.403, 0.0, 0.096]) and rule.count == 1  # 5 mm: untouched
    with pytest.raises(ValueError, match="max_step_m"):
        VelocityLimitConfig(max_step_m=0.0)
    VelocityLimitConfig(enabled=False, max_step_m=0.0)  # a switched-off rule needs no valid step


def test_planned_contact_height_comes_from_the_plan_only():
    from brickcraft.sim.geometry import STUD_HEIGHT_M, brick_pose_m
    from brickcraft.skills.pick import PickConfig

    step = stack_step()
    seated = float(brick_pose_m(step.tgt, (5, 7))[0][2])  # the structure's horizontal placement does not matter
    assert planned_contact_ee_z(step) == pytest.approx(seated + STUD_HEIGHT_M + PickConfig().grasp_z_offset_m)


def test_slow_zone_bounds_the_touch_down():
    rule = SlowZone(SlowZoneConfig(zone_m=0.008, step_m=0.0015), reach_m=0.01)
    rule.reset(context())
    z0 = rule.contact_z
    assert z0 == pytest.approx(planned_contact_ee_z(stack_step()))

    def cmd(z_ee, z_cmd, st=None):
        a = command(z=z_cmd)
        rule.apply(a, proprio(z=z_ee), st or state())
        return float(a.pos_m[2])

    assert cmd(z0 + 0.05, z0 + 0.04) == pytest.approx(z0 + 0.04)  # far above: the policy's speed
    assert cmd(z0 + 0.004, z0 - 0.01) == pytest.approx(z0 + 0.0025)  # in the zone: 1.5 mm per cycle
    assert cmd(z0 + 0.012, z0) == pytest.approx(z0 + 0.008 - 0.0015)  # entering: stops just inside the zone
    assert cmd(z0 + 0.004, z0 + 0.02) == pytest.approx(z0 + 0.02)  # rising is free
    assert rule.count == 2
    assert cmd(z0 + 0.004, z0 - 0.01, state(released_at=3)) == pytest.approx(z0 - 0.01)  # after the release: off
    with pytest.raises(ValueError, match="slow_zone"):
        SlowZoneConfig(zone_m=-0.01)


def test_slow_zone_without_a_velocity_limit_only_acts_inside_the_zone():
    # reach 0 (velocity limit off): from above the zone nothing bounds a command, as before the split
    rule = SlowZone(SlowZoneConfig(zone_m=0.008, step_m=0.0015), reach_m=0.0)
    rule.reset(context())
    z0 = rule.contact_z
    a = command(z=z0 - 0.01)
    rule.apply(a, proprio(z=z0 + 0.012), state())
    assert float(a.pos_m[2]) == pytest.approx(z0 - 0.01) and rule.count == 0


def test_guarded_move_asks_for_a_force_limit_only_while_holding():
    rule = GuardedMove(GuardedMoveConfig(max_push_n=10.0), SignalsConfig(open_below=0.5))
    a = command(gripper=1.0)
    rule.apply(a, proprio(), state())
    assert a.max_push_n == 10.0
    opened = command(gripper=0.2)
    rule.apply(opened, proprio(), state())
    assert opened.max_push_n == 0.0  # releasing: no guarded move
    after = command(gripper=1.0)
    rule.apply(after, proprio(), state(released_at=2))
    assert after.max_push_n == 0.0 and rule.count == 1
    with pytest.raises(ValueError, match="max_push_n"):
        GuardedMoveConfig(max_push_n=0.0)
