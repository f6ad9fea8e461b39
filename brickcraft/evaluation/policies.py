"""Picklable policy specs for the evaluation recipes, and per-trial policy objects built from them.

A :class:`PolicySpec` names the registered policy stage (``policy.scripted``, ``policy.diffusion``,
``policy.gi_dp``, or any stage with a ``policy`` output) and its config dict, as the recipe's ``policy`` group
selected it. It crosses process boundaries (a map over the process executor pickles it to every worker); each
worker builds the policy object once (the expensive part: loading a checkpoint) and derives a fresh, seeded
per-trial policy from it with :func:`trial_policy`, so a trial's result depends only on its spec and seed, never
on which trials the same worker ran before.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass(frozen=True)
class PolicySpec:
    """Which policy to evaluate.

    Attributes:
        stage: registered stage name that builds the policy (its output port ``policy``).
        config: that stage's config values (plain dict, as in ``stages/policy/<option>.yaml`` without ``_stage_``).
        label: human-readable name for reports and chart titles.
    """

    stage: str = "policy.scripted"
    config: dict = field(default_factory=dict)
    label: str = "scripted"

    def key(self) -> tuple:
        """A hashable identity (stage + sorted config repr) to reuse a built policy for equal specs."""
        return self.stage, repr(sorted(self.config.items(), key=lambda kv: kv[0]))


def policy_label(stage: str, config: dict) -> str:
    """``scripted`` / ``diffusion (policy.pt, overlay dim)`` / ``gi_dp (policy.pt)``: the report's policy label."""
    impl = stage.split(".", 1)[-1]
    ckpt = str(config.get("checkpoint") or "")
    if not ckpt:
        return impl
    parts = [Path(ckpt).name]
    if impl != "gi_dp" and config.get("overlay"):
        parts.append(f"overlay {str(config['overlay']).removeprefix('overlay.')}")
    abl = config.get("ablations") or []
    if abl:
        parts.append("ablation " + "+".join(str(a) for a in ([abl] if isinstance(abl, str) else abl)))
    return f"{impl} ({', '.join(parts)})"


def trial_policy(base: Any, seed: int) -> Any:
    """A fresh policy for one trial, seeded by the trial seed, sharing ``base``'s loaded weights.

    * :class:`~brickcraft.skills.scripted.ScriptedExpert`: a new expert with the same config and ``seed``
      (exactly what :func:`~brickcraft.execution.jobs.run_job` runs without a policy, so the scripted numbers are
      reproduced).
    * :class:`~brickcraft.skills.learned.LearnedPolicy`: a new closed-loop wrapper around the same loaded
      ``DiffusionPolicy`` with ``seed`` mixed into its noise seed (fresh history and queue).
    * :class:`~brickcraft.skills.approach.CoarseApproachPolicy` (and its subclass, the look approach): a new
      approach of the same kind around the inner policy's copy.
    * anything with ``for_trial(seed)``: that; any other object is reused as is (it must reset itself in
      ``reset(ctx, obs)``).
    """
    from brickcraft.skills.approach import CoarseApproachPolicy
    from brickcraft.skills.learned import LearnedPolicy
    from brickcraft.skills.scripted import ScriptedExpert

    if isinstance(base, CoarseApproachPolicy):  # a fresh approach (coarse or look) around a fresh inner policy
        return type(base)(trial_policy(base.inner, seed), base.cfg)

    if isinstance(base, ScriptedExpert):
        return ScriptedExpert(dataclasses.replace(base.cfg), int(seed))
    if isinstance(base, LearnedPolicy):
        cfg = dataclasses.replace(base.cfg, seed=int(base.cfg.seed) * 100_003 + int(seed))
        return LearnedPolicy(base.policy, cfg)
    make = getattr(base, "for_trial", None)
    return make(int(seed)) if callable(make) else base
