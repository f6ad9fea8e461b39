"""The ``policy=null`` control: the learned policy's loop and rules with a straight-down "network"."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from controller_helpers import context, proprio

from brickcraft.skills.controller import RULE_ORDER
from brickcraft.skills.learned import LearnedConfig
from brickcraft.skills.null_policy import NullConfig, NullPolicy

ROOT = Path(__file__).resolve().parents[2]


class _Obs:
    """A world-free observation: proprio at (0.4, 0.0, z) with wrist force z ``fz``."""

    def __init__(self, z: float, fz: float = 0.0, opening: float = 0.03):
        raw = proprio(z=z, fz=fz, opening=opening).raw
        self.frames = {}
        self.proprio = type("P", (), {"as_array": lambda self_: raw, "ee_pos_m": raw[:3],
                                      "ee_quat": raw[3:7]})()
        self.commanded = (raw[:3].copy(), 0.3)
        self.manual = None


def _started(cfg: NullConfig | None = None) -> NullPolicy:
    pol = NullPolicy(cfg)
    ctx = type("Ctx", (), {"step": context().step, "calibration": type("C", (), {"control_hz": 10.0})()})()
    pol.reset(ctx, _Obs(0.3))
    return pol


def test_same_controller_rules_as_the_learned_policy():
    from brickcraft.skills.controller import build_controller

    learned = build_controller(LearnedConfig().rules, LearnedConfig().signals)
    assert NullPolicy().controller.names == learned.names == RULE_ORDER
    # the option file and the learned policy's option file set the same rules and signals
    null = yaml.safe_load((ROOT / "stages/policy/null.yaml").read_text())
    diff = yaml.safe_load((ROOT / "stages/policy/diffusion.yaml").read_text())
    assert null["rules"] == diff["rules"] and null["signals"] == diff["signals"]
    assert NullConfig(**{k: v for k, v in null.items() if k != "_stage_"}) == NullConfig()


def test_descends_straight_down_from_the_start_with_the_gripper_closed():
    pol = _started()
    assert pol.handover == "staging" and pol.views == () and pol.perception is None and not pol.privileged
    z = z0 = 0.3  # far above the slow zone of the layer-4 target
    for k in range(12):
        a = pol.act(_Obs(z))
        assert a.pos_m[:2] == pytest.approx([0.4, 0.0]) and a.yaw_rad == pytest.approx(0.3)
        assert a.gripper == 1.0 and a.max_push_n == 12.0  # the guarded move rule ran
        # predicted from the chunk's first proprio: 8 mm per cycle below it
        if k % 8 == 0:
            z0 = z
        assert a.pos_m[2] == pytest.approx(z0 - 0.008 * (k % 8 + 1))
        z = float(a.pos_m[2])
        assert pol.phase == "approach" and not pol.done
    assert pol.chunks == 2


def test_press_timeout_releases_and_termination_ends_after_the_retreat():
    pol = _started(NullConfig(rules={"termination": {"retreat_m": 0.02, "retreat_cycles": 50}}))
    z = 0.05
    for k in range(9):  # a full press: the press timeout opens after 8 pressing cycles
        a = pol.act(_Obs(z, fz=12.0))
        assert (a.gripper == 0.0) is (k == 8)
    assert pol.phase == "release"
    for _ in range(7):  # the queued chunk runs out (held by the force guard, gripper latched open)
        a = pol.act(_Obs(z))
        assert a.gripper == 0.0
    a = pol.act(_Obs(z))  # the next chunk rises
    assert a.pos_m[2] > z and a.gripper == 0.0 and pol.phase == "retreat"
    while not pol.done:
        z += 0.008
        pol.act(_Obs(z))
    assert z >= 0.05 + 0.02 - 1e-9
    with pytest.raises(RuntimeError, match="after done"):
        pol.act(_Obs(z))


def test_grasp_loss_preempts_the_chunk():
    pol = _started()
    pol.act(_Obs(0.2, opening=0.03))
    a = pol.act(_Obs(0.2, opening=0.01))
    assert pol.done and pol.aborted and pol.phase == "lost" and a.gripper == 0.0


def test_config_checks_and_stage():
    with pytest.raises(ValueError):
        NullConfig(descend_mps=0.0)
    with pytest.raises(ValueError):
        NullConfig(action_horizon=17)
    with pytest.raises(ValueError, match="rules.slow_zone.nope"):
        NullConfig(rules={"slow_zone": {"nope": 1}})
    from brickcraft.engine.context import make_context
    from brickcraft.engine.stage import registered_stages
    from brickcraft.skills.stages import NullPolicyStage

    assert registered_stages()["policy.null"] is NullPolicyStage
    stage = NullPolicyStage(NullConfig(descend_mps=0.05))
    out = stage.run(make_context("policy"))
    assert isinstance(out["policy"], NullPolicy) and out["policy"].cfg.descend_mps == 0.05


def _world_with_target_held(shift_studs: int):
    """A stack trial's world (as the demonstrations'), the target held 6 cm above a pose ``shift_studs`` along x."""
    from brickcraft.data.collect import DemoJob, demo_job
    from brickcraft.execution.cases import seen_cases
    from brickcraft.execution.trial import hold_in_hand
    from brickcraft.sim.build import build_world
    from brickcraft.sim.privileged import Privileged
    from brickcraft.sim.trial import make_trial

    case, _ = seen_cases("designs/eval", ["stack"])[0]
    job = demo_job(DemoJob(0, case, 7, ""))
    step = case.plan_step()
    world = build_world(make_trial(step.after, 7, job.trial), job.world)
    for b in step.before:
        world.add_brick(b, locked=True)
    x, y, z = step.tgt.pos
    hold_in_hand(Privileged(world), step.tgt.moved((x + shift_studs, y, z)))
    world.settle(1)
    return world, step


@pytest.mark.parametrize("shift_studs, placed", [(0, True), (3, False)])
def test_in_a_world_it_places_only_when_started_above_the_target(shift_studs, placed):
    # the evidence: from the old privileged start (above the target) going straight down succeeds; from
    # a start that tells nothing (here 4.8 cm off) it cannot
    from brickcraft.execution.context import observe, step_context

    world, step = _world_with_target_held(shift_studs)
    try:
        pol = NullPolicy()
        ctx = step_context(world, step)
        obs = observe(world, pol.views, seg=False)
        pol.reset(ctx, obs)
        start = np.asarray(obs.proprio.ee_pos_m).copy()
        cycles = 0
        while not pol.done and cycles < 200:
            a = pol.act(obs)
            # the start's x/y throughout (the velocity limit pulls the command towards the EE by a few microns)
            assert math.hypot(*(a.pos_m[:2] - start[:2])) < 1e-3
            world.step(a)
            cycles += 1
            obs = observe(world, pol.views, seg=False)
        assert pol.done
        eng = world.engaged().get(step.tgt.id)
        assert (eng is not None and tuple(eng[0]) == tuple(step.tgt.pos) and eng[1] % 4 == step.tgt.rot % 4) is placed
    finally:
        world.close()


def test_policy_null_override_selects_the_null_option():
    """``policy=null`` on the command line picks stages/policy/null.yaml (Hydra alone reads it as "no option")."""
    from pathlib import Path

    from brickcraft.engine.recipe import load_recipe

    recipe = Path(__file__).resolve().parents[2] / "recipes" / "castle.yaml"
    assert load_recipe(recipe, ["policy=null"]).cfg.policy._stage_ == "policy.null"
    assert load_recipe(recipe, []).cfg.policy._stage_ == "policy.diffusion"
