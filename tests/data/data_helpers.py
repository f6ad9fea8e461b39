"""Helpers of the data tests: synthetic episodes (no simulator)."""

from __future__ import annotations

import numpy as np


def synthetic_episode(t: int, hw: int = 8, seed: int = 0) -> dict[str, np.ndarray]:
    """A random episode with every per-step field at image size ``hw``."""
    rng = np.random.default_rng(seed)
    proprio = rng.normal(size=(t, 11)).astype(np.float32)
    return {
        "ws_rgb": rng.integers(0, 256, (t, hw, hw, 3), dtype=np.uint8),
        "wrist_rgb": rng.integers(0, 256, (t, hw, hw, 3), dtype=np.uint8),
        "proprio": proprio,
        "action": rng.normal(size=(t, 5)).astype(np.float32),
        "ee_pos_m": proprio[:, :3].copy(),
        "gripper": proprio[:, 7].copy(),
        "wrist_force_n": proprio[:, 8:11].copy(),
        "mask_ref": rng.random((t, hw, hw)) < 0.1,
        "mask_str": rng.random((t, hw, hw)) < 0.3,
        "mask_grip": rng.random((t, hw, hw)) < 0.2,
        "mask_tgt": rng.random((t, hw, hw)) < 0.05,
        "tau": np.array([0, 0, 1, 0, seed % 2, 0], dtype=np.int64),
    }


def info(skill: str = "stack", split: str = "seen", success: bool = True, seed: int = 0) -> dict:
    return {"case": f"{skill}_{split}_00", "structure": f"{skill}_{split}_00", "ref_id": "b1", "target_id": "b2",
            "skill": skill, "split": split, "seed": seed, "success": success}


