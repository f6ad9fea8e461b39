"""Controller rules of the gripper and the end: grasp-loss abort, release latch, hold until contact, termination,
and the controller that runs them in order."""

from __future__ import annotations

import numpy as np
import pytest
from controller_helpers import command, context, proprio, state

from brickcraft.skills.controller import (Controller, GraspLoss, GraspLossConfig, HoldUntilContact,
                                          HoldUntilContactConfig, ReleaseLatch, ReleaseLatchConfig, RulesConfig,
                                          SignalsConfig, Termination, TerminationConfig, build_controller)

SIGNALS = SignalsConfig(open_below=0.5, contact_n=3.0, press_force_n=10.0, contact_cycles=2)


def test_grasp_loss_ends_the_skill_with_the_hand_open_holding_its_pose():
    rule = GraspLoss(GraspLossConfig(opening_m=0.005))
    rule.reset(context())
    st = state(yaw_cmd=0.7)
    assert rule.preempt(proprio(opening=0.031), st) is None  # the first cycle: the held width
    assert rule.preempt(proprio(opening=0.029), st) is None  # pads settling
    a = rule.preempt(proprio(z=0.12, opening=0.012), st)  # closing on nothing
    assert a is not None and a.gripper == 0.0 and a.yaw_rad == pytest.approx(0.7)
    assert np.allclose(a.pos_m, [0.4, 0.0, 0.12])
    assert st.done and st.aborted and st.phase == "lost" and rule.count == 1
    rule.reset(context())
    released = state(released_at=3)
    assert rule.preempt(proprio(opening=0.031), released) is None
    assert rule.preempt(proprio(opening=0.0), released) is None  # after the release closing is no loss
    assert not released.done


def test_release_latch_after_contact():
    rule = ReleaseLatch(ReleaseLatchConfig(below=0.9))
    touched = state(touched=True)
    for g, want in ((0.95, 0.95), (0.6, 0.0)):  # closed enough stays; a hesitant vote is the release
        a = command(gripper=g)
        rule.apply(a, proprio(), touched)
        assert a.gripper == pytest.approx(want)
    a = command(gripper=0.8)
    rule.apply(a, proprio(), state())
    assert a.gripper == pytest.approx(0.8)  # before any contact a 0.8 still holds
    a = command(gripper=1.0)
    rule.apply(a, proprio(), state(released_at=5))
    assert a.gripper == 0.0  # and after the release it stays open
    with pytest.raises(ValueError, match="below"):
        ReleaseLatchConfig(below=1.0)


def test_hold_until_contact_keeps_a_free_air_release_closed():
    rule = HoldUntilContact(HoldUntilContactConfig(), SIGNALS)
    a = command(gripper=0.2)
    rule.apply(a, proprio(), state())
    assert a.gripper == 1.0 and rule.count == 1  # no release in free air
    for st in (state(touched=True), state(released_at=1)):
        a = command(gripper=0.2)
        rule.apply(a, proprio(), st)
        assert a.gripper == pytest.approx(0.2)  # after the touch (or the release) it opens


def test_termination_after_release_and_retreat_or_cycle_limits():
    rule = Termination(TerminationConfig(retreat_m=0.02, retreat_cycles=50, max_cycles=150), SIGNALS)
    st = state()

    def cycle(z, g, fz=0.0):
        rule.apply(command(gripper=g), proprio(z=z, fz=fz), st)
        st.cycle += 1  # the controller counts the cycle

    cycle(0.10, 1.0, fz=12.0)
    assert st.phase == "press" and not st.released
    cycle(0.10, 0.0)  # first open command: the release
    assert st.phase == "release" and st.released_at == 1 and st.release_z_m == pytest.approx(0.10)
    for z in (0.105, 0.11, 0.115):
        cycle(z, 0.0)
        assert st.phase == "retreat" and not st.done
    cycle(0.121, 0.0)  # 2 cm above the release height
    assert st.done
    timed = Termination(TerminationConfig(retreat_m=1.0, retreat_cycles=3, max_cycles=150), SIGNALS)
    st2 = state(released_at=0, release_z_m=0.1, cycle=2)
    timed.apply(command(gripper=0.0), proprio(z=0.1), st2)
    assert not st2.done
    st2.cycle = 3
    timed.apply(command(gripper=0.0), proprio(z=0.1), st2)
    assert st2.done  # retreat_cycles after the release, without the rise
    capped = Termination(TerminationConfig(max_cycles=4), SIGNALS)
    st3 = state(cycle=2)
    capped.apply(command(), proprio(), st3)
    assert not st3.done
    st3.cycle = 3
    capped.apply(command(), proprio(), st3)
    assert st3.done  # the fourth cycle is the last


def test_controller_runs_the_rules_in_order_and_shares_the_touch_state():
    ctl = build_controller(RulesConfig(), SIGNALS)
    assert ctl.names == ("grasp_loss", "release_latch", "hold_until_contact", "press_timeout", "velocity_limit",
                         "slow_zone", "contact_press", "force_guard", "guarded_move", "termination")
    ctl.reset(context(), yaw_rad=0.3)
    assert ctl.state.phase == "approach" and ctl.state.yaw_cmd == pytest.approx(0.3)
    z = ctl.rule("slow_zone").contact_z + 0.002
    a = command(z=z, gripper=0.2)  # an early release vote in free air: held closed by hold_until_contact ...
    ctl.apply(a, proprio(z=z))
    assert a.gripper == 1.0 and a.max_push_n == 12.0 and not ctl.state.released  # ... so guarded_move sees it closed
    for _ in range(2):  # two cycles touching: contact
        ctl.apply(command(z=z), proprio(z=z, fz=5.0))
    assert ctl.state.touched and ctl.state.cycle == 3
    a = command(z=z, gripper=0.7)  # now a hesitant vote is the release (latch), and termination sees it
    ctl.apply(a, proprio(z=z, fz=5.0))
    assert a.gripper == 0.0 and ctl.state.released_at == 3 and ctl.state.phase == "release"
    assert ctl.counts["hold_until_contact"] == 1 and ctl.counts["release_latch"] == 1
    ctl.reset(context(), yaw_rad=0.0)
    assert not ctl.state.touched and ctl.state.cycle == 0 and sum(ctl.counts.values()) == 0


def test_switched_off_rules_leave_the_list_and_a_rule_appears_once():
    rules = RulesConfig(press_timeout={"enabled": False}, velocity_limit={"enabled": False},
                        slow_zone={"enabled": False})
    ctl = build_controller(rules, SIGNALS)
    assert "press_timeout" not in ctl.names and "slow_zone" not in ctl.names and ctl.names[-1] == "termination"
    with pytest.raises(KeyError, match="press_timeout"):
        ctl.rule("press_timeout")
    term = Termination(TerminationConfig(), SIGNALS)
    with pytest.raises(ValueError, match="twice"):
        Controller([term, term], SIGNALS)
