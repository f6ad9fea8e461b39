"""Controller rules of the press: press compliance in contact, force guard, press timeout."""

from __future__ import annotations

import numpy as np
import pytest
from controller_helpers import EE, command, context, proprio, state

from brickcraft.skills.controller import (ContactPress, ContactPressConfig, ForceGuard, ForceGuardConfig,
                                          PressTimeout, PressTimeoutConfig, SignalsConfig)

SIGNALS = SignalsConfig(open_below=0.5, contact_n=3.0, press_force_n=10.0, contact_cycles=2)


def test_contact_press_bounds_the_push_and_supplies_the_engagement_force():
    rule = ContactPress(ContactPressConfig(step_m=0.001, max_depth_m=0.002), SIGNALS)
    rule.reset(context())
    st = state()

    def z_after(dz, fz):
        a = command(z=0.1 + dz)
        rule.apply(a, proprio(z=0.1, fz=fz), st)
        return float(a.pos_m[2])

    assert z_after(0.0, 5.0) == pytest.approx(0.1)  # one cycle of force is not contact yet
    assert z_after(0.0, 5.0) == pytest.approx(0.099)  # in contact: holding becomes a 1 mm push
    assert z_after(-0.01, 5.0) == pytest.approx(0.098)  # a deep push is bounded to max_depth_m
    assert z_after(0.0, 12.0) == pytest.approx(0.1)  # a full press: holding stays holding
    assert z_after(0.02, 5.0) == pytest.approx(0.12)  # lifting is the policy's call
    assert rule.count == 2
    assert z_after(0.0, 0.0) == pytest.approx(0.1)  # the force is gone: the streak starts over
    assert z_after(0.0, 5.0) == pytest.approx(0.1)


def test_contact_press_follow_keeps_the_ee_xy_and_is_silent_after_the_release():
    rule = ContactPress(ContactPressConfig(xy="follow"), SIGNALS)
    rule.reset(context())
    off = (0.402, -0.001)
    for expect in (off, EE[:2]):  # the first cycle is not contact; the second is: x/y follow the EE
        a = command(z=0.099, xy=off)
        rule.apply(a, proprio(z=0.1, fz=5.0), state())
        assert np.allclose(a.pos_m[:2], expect)
    a = command(z=0.09, xy=off)
    rule.apply(a, proprio(z=0.1, fz=5.0), state(released_at=4))
    assert np.allclose(a.pos_m, [*off, 0.09])
    with pytest.raises(ValueError, match="xy"):
        ContactPressConfig(xy="stiff")


def test_force_guard_holds_the_press_height_once_the_wrist_feels_the_studs():
    rule = ForceGuard(ForceGuardConfig(), SIGNALS)
    rule.reset(context())

    def z_after(z_cmd, fz, grip=1.0):
        a = command(z=z_cmd, gripper=grip)
        rule.apply(a, proprio(z=0.1, fz=fz), state())
        return float(a.pos_m[2])

    assert z_after(0.100, 2.0) == pytest.approx(0.100)  # free motion: untouched
    assert z_after(0.097, 14.0) == pytest.approx(0.097)  # a one-cycle spike (inertia of a fast move): not contact
    assert z_after(0.095, 6.0) == pytest.approx(0.095)  # below the threshold
    assert z_after(0.092, 12.0) == pytest.approx(0.092)  # contact begins ...
    assert z_after(0.090, 12.5) == pytest.approx(0.095)  # ... sustained: no lower than the command before it
    assert z_after(0.080, 13.0) == pytest.approx(0.095) and rule.count == 2
    assert z_after(0.120, 0.0, grip=0.0) == pytest.approx(0.120)  # rising after the release is free
    rule.reset(context())
    assert rule.z_floor is None and z_after(0.05, 0.0) == pytest.approx(0.05)  # a new skill execution


def test_force_guard_without_an_earlier_command_floors_at_the_ee_height():
    rule = ForceGuard(ForceGuardConfig(), SIGNALS)
    rule.reset(context())
    for z_cmd in (0.09, 0.09):  # pressing from the first cycle on
        a = command(z=z_cmd)
        rule.apply(a, proprio(z=0.1, fz=12.0), state())
    assert rule.z_floor == pytest.approx(0.1) and float(a.pos_m[2]) == pytest.approx(0.1)


def test_press_timeout_releases_after_a_sustained_full_press():
    rule = PressTimeout(PressTimeoutConfig(cycles=3), SIGNALS)
    rule.reset(context())

    def grip(fz, g=1.0, st=None):
        a = command(gripper=g)
        rule.apply(a, proprio(fz=fz), st or state())
        return a.gripper

    assert [grip(12.0), grip(12.0), grip(5.0)] == [1.0, 1.0, 1.0]  # an interrupted press starts over
    assert [grip(12.0) for _ in range(4)] == [1.0, 1.0, 1.0, 0.0]  # the fourth full-press cycle releases
    assert rule.count == 1
    assert grip(12.0, st=state(released_at=7)) == 1.0  # after the release the latch, not this rule, decides
    rule.reset(context())
    assert rule.streak == 0 and grip(12.0) == 1.0  # a new skill execution starts counting afresh
    with pytest.raises(ValueError, match="cycles"):
        PressTimeoutConfig(cycles=0)
