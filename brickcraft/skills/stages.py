"""Engine adapters of the skills: the pick configuration and the scripted assembly policy."""

from __future__ import annotations

from dataclasses import asdict

from brickcraft.engine.stage import Stage, register
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert


@register("pick.pose")
class PickPoseStage(Stage):
    """The pose-based pick skill's parameters (simulator pose + noise as the 6D-estimation stand-in)."""

    version = "1"
    outputs = {"pick": PickConfig}
    Config = PickConfig

    def run(self, ctx):
        return {"pick": PickConfig(**asdict(self.config))}


@register("policy.scripted")
class ScriptedPolicyStage(Stage):
    """The scripted assembly expert as a policy object (``reset(step, world)``, ``act(obs)``, ``done``)."""

    version = "1"
    outputs = {"policy": ScriptedExpert}
    cacheable = False
    Config = ScriptedConfig

    def run(self, ctx):
        return {"policy": ScriptedExpert(ScriptedConfig(**asdict(self.config)), int(getattr(ctx, "seed", 0)))}
