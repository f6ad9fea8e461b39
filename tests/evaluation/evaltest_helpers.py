"""Helpers of the evaluation tests: real evaluation cases and tiny untrained policy checkpoints."""

from __future__ import annotations

from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[2]
EVAL_DIR = REPO / "designs" / "eval"

#: a very small policy (fast to build and run on CPU); the untrained weights make it fail its trials
TINY = {"encoder": {"resize": 32, "crop": 32, "shift_px": 2, "feature_dim": 8, "channels": [4, 8],
                    "strides": [2, 2], "keypoints": 4},
        "unet": {"down_dims": [8, 16], "kernel_size": 3, "n_groups": 4, "step_embed_dim": 8},
        "scheduler": {"num_inference_steps": 2}}


def eval_cases(names: list[str]) -> list:
    """The named evaluation cases of ``designs/eval`` (e.g. ``stack_seen_00``)."""
    from brickcraft.reasoning.evalset import load_eval_case

    return [load_eval_case(EVAL_DIR / f"{n}.yaml") for n in names]


def tiny_checkpoint(path: Path, variant: str = "brickcraft", seed: int = 0) -> Path:
    """An untrained tiny policy with normalizers fitted on random data near the workspace, saved to ``path``."""
    from brickcraft.skills.diffusion import DiffusionPolicy
    from brickcraft.skills.learned import expected_policy_config

    cfg = expected_policy_config("gi_dp" if variant == "gi_dp" else "small", {**TINY, "seed": seed})
    rng = np.random.default_rng(seed)
    pos = np.array([0.45, 0.0, 0.12]) + rng.uniform(-0.02, 0.02, (40, 3))
    # relative-frame actions (offsets from the current pose); the gripper stays closed: never releases
    actions = np.c_[rng.uniform(-0.02, 0.02, (40, 3)), rng.uniform(-0.1, 0.1, 40), np.ones(40)]
    proprio = np.c_[pos, np.tile([1.0, 0, 0, 0], (40, 1)), np.ones(40), rng.normal(size=(40, 3))]
    policy = DiffusionPolicy(cfg)
    policy.fit_normalizers(actions, proprio)
    return policy.save_checkpoint(path, {"overlay": "dim"})
