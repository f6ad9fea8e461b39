"""The controller's config tree (stages/policy/*.yaml -> LearnedConfig) and the named proprio layout."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest
import yaml

from brickcraft.skills.controller import RULE_ORDER, SignalsConfig
from brickcraft.skills.learned import LearnedConfig, SamplerConfig, set_config_key
from brickcraft.skills.proprio import PROPRIO_LAYOUT, RAW_PROPRIO_DIM, ProprioView

ROOT = Path(__file__).resolve().parents[2]


def _leaves(obj, prefix=""):
    """Dotted leaf -> value of a dataclass tree or a nested mapping."""
    items = dataclasses.asdict(obj).items() if dataclasses.is_dataclass(obj) else obj.items()
    out = {}
    for k, v in items:
        if isinstance(v, dict) and k != "policy":
            out.update(_leaves(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def test_the_stage_yaml_lists_every_key_with_the_code_defaults():
    data = yaml.safe_load((ROOT / "stages/policy/diffusion.yaml").read_text())
    data.pop("_stage_")
    data.pop("policy")
    code = _leaves(LearnedConfig(checkpoint=data["checkpoint"]))
    assert _leaves(data) == code  # same keys, same defaults: the YAML documents the config as it is
    assert list(data["rules"]) == list(RULE_ORDER)  # written in the order the rules apply


def test_gi_dp_inherits_diffusion_through_hydra_defaults():
    from omegaconf import OmegaConf

    from brickcraft.engine.recipe import compose

    d = OmegaConf.to_container(compose(ROOT / "recipes/castle.yaml", ["policy=diffusion"]).policy)
    g = OmegaConf.to_container(compose(ROOT / "recipes/castle.yaml",
                                       ["policy=gi_dp", "policy.rules.slow_zone.step_m=0.001"]).policy)
    assert g["_stage_"] == "policy.gi_dp" and g["preset"] == "gi_dp_look"
    assert g["checkpoint"].endswith("gi_dp_look2.pt")
    assert g["rules"]["slow_zone"]["step_m"] == 0.001  # a dotted override reaches the inherited tree
    g["rules"]["slow_zone"]["step_m"] = d["rules"]["slow_zone"]["step_m"]
    assert {k: v for k, v in g.items() if k not in ("_stage_", "preset", "checkpoint")} == \
        {k: v for k, v in d.items() if k not in ("_stage_", "preset", "checkpoint")}
    assert "defaults" not in g


def test_nested_groups_build_from_mappings_and_refuse_unknown_keys_and_types():
    cfg = LearnedConfig(sampler={"samples": 2}, signals={"press_force_n": 12},
                        rules={"slow_zone": {"step_m": 0.001}, "press_timeout": {"enabled": False}})
    assert isinstance(cfg.sampler, SamplerConfig) and cfg.sampler.samples == 2 and cfg.sampler.noise_scale_xy == 0.3
    assert isinstance(cfg.signals, SignalsConfig) and cfg.signals.press_force_n == 12.0
    assert isinstance(cfg.signals.press_force_n, float)  # YAML's 12 is a float field's 12.0
    assert cfg.rules.slow_zone.step_m == 0.001 and cfg.rules.slow_zone.zone_m == 0.008
    assert not cfg.rules.press_timeout.enabled
    with pytest.raises(ValueError, match=r"rules\.slow_zone\.zone: unknown key; valid keys: enabled, zone_m"):
        LearnedConfig(rules={"slow_zone": {"zone": 0.01}})
    with pytest.raises(ValueError, match=r"rules\.termination\.max_cycles expects int, got str"):
        LearnedConfig(rules={"termination": {"max_cycles": "many"}})
    with pytest.raises(ValueError, match=r"rules\.force_guard\.enabled expects bool"):
        LearnedConfig(rules={"force_guard": {"enabled": 1}})
    with pytest.raises(ValueError, match=r"sampler: samples must be >= 1"):
        LearnedConfig(sampler={"samples": 0})
    # a copy with another seed (evaluation.policies.trial_policy) keeps the groups
    again = dataclasses.replace(cfg, seed=5)
    assert again.rules == cfg.rules and again.seed == 5


def test_the_policy_stage_refuses_old_flat_keys_and_reports_nested_errors():
    from brickcraft.engine.validate import build_config
    from brickcraft.skills.stages import DiffusionPolicyStage

    errors: list = []
    assert build_config(DiffusionPolicyStage, {"slow_zone_m": 0.0}, "policy", errors) is None
    assert "unknown config key" in errors[0].message and "rules" in errors[0].message
    errors = []
    assert build_config(DiffusionPolicyStage, {"rules": {"slow_zone": {"zone": 1.0}}}, "policy", errors) is None
    assert "rules.slow_zone.zone: unknown key" in errors[0].message
    errors = []
    cfg = build_config(DiffusionPolicyStage, {"rules": {"velocity_limit": {"max_step_m": 0.004}}}, "policy", errors)
    assert not errors and cfg.rules.velocity_limit.max_step_m == 0.004


def test_a_recipe_override_reaches_the_built_policy_config():
    from omegaconf import OmegaConf

    from brickcraft.engine.recipe import compose
    from brickcraft.evaluation.stages import _policy_stage_class, resolve_policy_spec

    c = compose(ROOT / "recipes/eval_skills.yaml", ["policy=diffusion", "policy.rules.press_timeout.cycles=5",
                                                    "policy.sampler.samples=1"])
    spec = resolve_policy_spec(OmegaConf.to_container(c.policy, resolve=True), "overlay.dim")
    cls = _policy_stage_class(spec.stage)
    cfg = cls.Config(**spec.config)  # what build_policy hands the stage (nested groups as plain dicts)
    assert cfg.rules.press_timeout.cycles == 5 and cfg.sampler.samples == 1
    assert cfg.rules.release_latch.below == 0.9


def test_set_config_key_walks_dotted_keys_and_rechecks_the_group():
    cfg = LearnedConfig()
    set_config_key(cfg, "rules.slow_zone.step_m", 0.002)
    set_config_key(cfg, "sampler.samples", 1)
    set_config_key(cfg, "signals.press_force_n", 12)
    assert cfg.rules.slow_zone.step_m == 0.002 and cfg.sampler.samples == 1 and cfg.signals.press_force_n == 12.0
    with pytest.raises(KeyError, match="no config key 'slow_zone_m'"):
        set_config_key(cfg, "slow_zone_m", 0.0)
    with pytest.raises(ValueError, match="below"):
        set_config_key(cfg, "rules.release_latch.below", 1.5)
    assert cfg.rules.release_latch.below == 0.9  # a refused value leaves the config as it was
    with pytest.raises(ValueError, match=r"rules\.force_guard\.enabled expects bool"):
        set_config_key(cfg, "rules.force_guard.enabled", "no")


def test_proprio_view_names_the_simulator_layout():
    from brickcraft.sim.world import Proprio

    p = Proprio(np.array([0.1, 0.2, 0.3]), np.array([1.0, 0.0, 0.0, 0.0]), 0.031, np.array([0.5, -0.5, 7.0]))
    v = ProprioView(np.asarray(p.as_array(), dtype=np.float64))
    assert RAW_PROPRIO_DIM == 11 == sum(w for _, w in PROPRIO_LAYOUT)
    assert np.array_equal(v.ee_pos_m, p.ee_pos_m) and np.array_equal(v.ee_quat_xyzw, p.ee_quat)
    assert v.gripper_opening_m == p.gripper_opening_m and np.array_equal(v.wrist_force_n, p.wrist_force_n)
    assert v.ee_z_m == 0.3 and v.wrist_force_z_n == 7.0
    batch = ProprioView(np.stack([p.as_array()] * 4))
    assert batch.ee_pos_m.shape == (4, 3) and batch.wrist_force_z_n.shape == (4,)
    with pytest.raises(ValueError, match="11 values"):
        ProprioView(np.zeros(9))
