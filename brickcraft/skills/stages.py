"""Engine adapters of the skills: the pick configuration and the scripted assembly policy."""

from __future__ import annotations

from dataclasses import asdict

from brickcraft.engine.codec import register_dataclass
from brickcraft.engine.stage import Stage, register
from brickcraft.paths import resolve_repo_path
from brickcraft.skills.oracle_pick import OraclePickConfig
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.pixel_pick import PixelPickConfig
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert

register_dataclass("skills.PickConfig", PickConfig)  # the cacheable pick.* outputs
register_dataclass("skills.PixelPickConfig", PixelPickConfig)
register_dataclass("skills.OraclePickConfig", OraclePickConfig)


@register("pick.pose")
class PickPoseStage(Stage):
    """The pose-based pick skill's parameters (simulator pose + noise as the 6D-estimation stand-in)."""

    version = "1"
    outputs = {"pick": PickConfig}
    Config = PickConfig

    def run(self, ctx):
        return {"pick": PickConfig(**asdict(self.config))}


@register("pick.pixels")
class PickPixelsStage(Stage):
    """The pick from pixels (issue #16): the brick by type and colour among the pick area's scattered bricks,
    localized from the pick-area camera and the wrist camera's close look (brickcraft.skills.pixel_pick)."""

    version = "1"
    outputs = {"pick": PixelPickConfig}
    Config = PixelPickConfig

    def run(self, ctx):
        return {"pick": PixelPickConfig(**asdict(self.config))}


@register("pick.oracle")
class PickOracleStage(Stage):
    """PRIVILEGED upper bound of pick=pixels: the same skill with the simulator's poses as its localization."""

    version = "1"
    outputs = {"pick": OraclePickConfig}
    Config = OraclePickConfig

    def run(self, ctx):
        return {"pick": OraclePickConfig(**asdict(self.config))}


@register("policy.scripted")
class ScriptedPolicyStage(Stage):
    """The scripted assembly expert as a policy object (``reset(ctx, obs, privileged)``, ``act(obs)``, ``done``;
    a privileged demonstrator)."""

    version = "1"
    outputs = {"policy": ScriptedExpert}
    cacheable = False
    Config = ScriptedConfig

    def run(self, ctx):
        return {"policy": ScriptedExpert(ScriptedConfig(**asdict(self.config)), int(getattr(ctx, "seed", 0)))}


# -- learned skill: closed-loop diffusion policies (their training: train.diffusion in brickcraft.data.stages) ---------
import dataclasses as _dc  # noqa: E402
from pathlib import Path  # noqa: E402
from typing import Any  # noqa: E402

from brickcraft.skills.approach import CoarseApproachPolicy  # noqa: E402
from brickcraft.skills.learned import LearnedConfig, LearnedPolicy, load_learned_policy  # noqa: E402


@_dc.dataclass
class LearnedStageConfig(LearnedConfig):
    """``LearnedConfig`` plus ``policy``: nested overrides of the preset the checkpoint must match.

    Recipe keys: the handover keys, ``perception.<group>``, ``sampler.<key>``, ``signals.<key>`` and
    ``rules.<rule>.<key>`` (stages/policy/diffusion.yaml lists them all).
    """

    policy: dict = _dc.field(default_factory=dict)


def _learned_stage(ctx: Any, c: LearnedStageConfig) -> dict[str, Any]:
    # the nested groups (sampler, signals, rules) pass over as they are: already checked dataclasses
    lc = LearnedConfig(**{f.name: getattr(c, f.name) for f in _dc.fields(LearnedConfig)})
    pol = load_learned_policy(lc, dict(c.policy) or None)
    log = getattr(ctx, "log", None)
    if log is not None:
        extra = getattr(pol.policy, "checkpoint_extra", {}) or {}
        log.info("learned policy %s (%s, step %s, overlay %s, approach %s); controller rules: %s", lc.checkpoint,
                 pol.variant, extra.get("step"), extra.get("overlay"), lc.approach, ", ".join(pol.controller.names))
    return {"policy": pol}


@register("policy.diffusion")
class DiffusionPolicyStage(Stage):
    """The tau-conditioned diffusion policy (BrickCraft) from a checkpoint, as a closed-loop runner policy."""

    version = "2"  # 2: nested config groups (sampler, signals, rules.<rule>) instead of one flat list
    outputs = {"policy": LearnedPolicy | CoarseApproachPolicy}
    cacheable = False
    Config = LearnedStageConfig
    input_files = {"checkpoint": "file"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """As given when it exists, else relative to the repository root (as the stage itself looks)."""
        return resolve_repo_path(value)

    def run(self, ctx):
        return _learned_stage(ctx, self.config)


@_dc.dataclass
class GIDPStageConfig(LearnedStageConfig):
    """GI-DP defaults: the ``gi_dp_look`` preset (no tau, no situated manual; rendered goal image; the look window)."""

    preset: str = "gi_dp_look"


@register("policy.gi_dp")
class GIDPPolicyStage(DiffusionPolicyStage):
    """The goal-image diffusion baseline (GI-DP) from a checkpoint, as a closed-loop runner policy."""

    Config = GIDPStageConfig


@register("bench.policy")
class BenchPolicyStage(Stage):
    """Inference latency of a policy checkpoint per action chunk, one thread, for each ``samples`` count."""

    version = "1"
    inputs = {}
    outputs = {"results": list}
    cacheable = False
    input_files = {"checkpoint": "file"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """As given when it exists, else relative to the repository root (as the stage itself looks)."""
        return resolve_repo_path(value)

    @_dc.dataclass
    class Config:
        checkpoint: str = "brickcraft/skills/weights/policy_small_look_abs3.pt"
        samples: list = _dc.field(default_factory=lambda: [1, 4])
        denoise_steps: list = _dc.field(default_factory=lambda: [0])
        trace: list = _dc.field(default_factory=lambda: [True])  # the U-Net modes timed: trace (default) / eager
        iters: int = 30
        threads: int = 1

    def run(self, ctx):
        from brickcraft.skills.diffusion.bench import bench_checkpoint_inference

        c = self.config
        path = resolve_repo_path(c.checkpoint)
        if not path.is_file():
            raise FileNotFoundError(f"bench.policy: no checkpoint at {c.checkpoint!r} (looked at {path})")
        bad = [t for t in c.trace if not isinstance(t, bool)]
        if bad or not c.trace:
            raise ValueError(f"bench.policy: trace must be a non-empty list of true/false, got {list(c.trace)}")
        rows = bench_checkpoint_inference(str(path), list(c.samples), c.iters, c.threads, int(getattr(ctx, "seed", 0)),
                                          list(c.denoise_steps), [bool(t) for t in c.trace])
        m = {}
        for r, n in zip(rows, [n for _ in c.trace for n in c.denoise_steps for _ in c.samples]):
            key = (f"samples_{r['samples']}" + (f"/steps_{r['denoise_steps']}" if n else "")
                   + ("" if r["trace"] else "/eager"))
            m[f"policy/infer_ms_median/{key}"] = round(r["infer_ms_median"], 2)
            m[f"policy/infer_cpu_ms_median/{key}"] = round(r["infer_cpu_ms_median"], 2)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        log = getattr(ctx, "log", None)
        for r in rows:
            if log is not None:
                log.info("%s samples=%d, %d DDIM steps, %s U-Net: %.1f ms/chunk median (p90 %.1f, CPU %.1f), "
                         "%d thread(s)", path.name, r["samples"], r["denoise_steps"],
                         "traced" if r["trace"] else "eager", r["infer_ms_median"], r["infer_ms_p90"],
                         r["infer_cpu_ms_median"], r["threads"])
        return {"results": rows}


# -- issue #15 controls: the null policy (the learned policy's loop with the network replaced by a descent) and the
# servo baseline (target from pixels, then the scripted expert's waypoints) ----------------------------------------
from brickcraft.skills.null_policy import NullConfig, NullPolicy  # noqa: E402
from brickcraft.skills.servo import ServoConfig, ServoPolicy  # noqa: E402


class _ControlStage(Stage):
    """A control policy built from a copy of its config (a fresh one per run: the stage instance is reused)."""

    version = "1"
    cacheable = False
    seeded = False
    policy_class: type = object

    def run(self, ctx):
        return {"policy": self.policy_class(_dc.replace(self.config))}


@register("policy.null")
class NullPolicyStage(_ControlStage):
    """The ``policy=null`` control: straight down from the start under the learned policy's controller rules
    (``approach: coarse``: from the coarse approach's hover)."""

    outputs = {"policy": NullPolicy | CoarseApproachPolicy}
    Config = NullConfig
    policy_class = NullPolicy

    def run(self, ctx):
        from brickcraft.skills.approach import with_approach

        cfg = _dc.replace(self.config)
        return {"policy": with_approach(NullPolicy(cfg), cfg.approach, cfg.coarse)}


@register("policy.servo")
class ServoPolicyStage(_ControlStage):
    """The ``policy=servo`` baseline: the target pose from M_ref, depth, calibration and tau; scripted waypoints."""

    outputs = {"policy": ServoPolicy}
    Config = ServoConfig
    policy_class = ServoPolicy


from brickcraft.skills.wrist_servo import WristServoConfig, WristServoPolicy  # noqa: E402


@register("policy.servo_wrist")
class WristServoPolicyStage(_ControlStage):
    """The servo refined by a close look of the wrist camera (issue 15 control; not learned, not privileged)."""

    outputs = {"policy": WristServoPolicy}
    Config = WristServoConfig
    policy_class = WristServoPolicy
