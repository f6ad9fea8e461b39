"""Self-describing policy checkpoints: config + weights + EMA + normalizers + signatures, written atomically."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any

import torch

from .config import DiffusionPolicyConfig, config_diff, config_from_dict, config_to_dict, signature
from .policy import DiffusionPolicy

FORMAT = "brickcraft.diffusion_policy/1"


class CheckpointConfigMismatch(ValueError):
    """A checkpoint's embedded config differs from the one a recipe expects."""

    def __init__(self, path: Path, diff: dict[str, tuple[Any, Any]]) -> None:
        self.path, self.diff = path, diff
        lines = [f"  {k}: checkpoint={a!r} expected={b!r}" for k, (a, b) in diff.items()]
        super().__init__(f"checkpoint {path} was trained with a different policy config; differing keys: "
                         f"{', '.join(diff)}\n" + "\n".join(lines))


def save_checkpoint(policy: DiffusionPolicy, path: str | Path, extra: dict[str, Any] | None = None) -> Path:
    """Write ``policy`` to ``path`` (temp file + ``os.replace``); returns the path.

    Payload: ``format``, ``config`` (plain dict), ``config_signature``, ``data_signature``, ``state_dict``
    (nets, EMA average, normalizers) and ``extra`` (caller's: optimiser state, step, losses, ...).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    cfg = config_to_dict(policy.config)
    payload = {"format": FORMAT, "config": cfg, "config_signature": signature(cfg),
               "data_signature": policy.data_signature, "state_dict": policy.state_dict(), "extra": extra or {}}
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        torch.save(payload, tmp)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return path


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """The raw payload of a checkpoint (tensors only; no code is unpickled)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no policy checkpoint at {path}")
    payload = torch.load(path, map_location="cpu", weights_only=True)
    if not isinstance(payload, dict) or payload.get("format") != FORMAT:
        raise ValueError(f"{path} is not a BrickCraft diffusion-policy checkpoint (format {FORMAT!r})")
    return payload


def load_checkpoint(path: str | Path, expect_config: DiffusionPolicyConfig | dict | None = None
                    ) -> DiffusionPolicy:
    """Rebuild the policy stored at ``path`` from the checkpoint alone.

    Args:
        path: a file written by :func:`save_checkpoint`.
        expect_config: when given (dataclass or dict), every key must match the embedded config, else
            :class:`CheckpointConfigMismatch` names the differing keys.

    Returns:
        The policy in eval mode, with ``data_signature`` restored and the caller's ``extra`` as
        ``policy.checkpoint_extra``.
    """
    path = Path(path)
    payload = read_checkpoint(path)
    stored = payload["config"]
    if expect_config is not None:
        expected = expect_config if isinstance(expect_config, dict) else config_to_dict(expect_config)
        diff = config_diff(stored, expected)
        if diff:
            raise CheckpointConfigMismatch(path, diff)
    if signature(stored) != payload.get("config_signature"):
        raise ValueError(f"checkpoint {path}: config signature does not match its config (corrupted file?)")
    policy = DiffusionPolicy(config_from_dict(DiffusionPolicyConfig, stored))
    policy.load_state_dict(payload["state_dict"])
    policy.data_signature = payload.get("data_signature", "")
    policy.checkpoint_extra = payload.get("extra", {})
    policy.eval()
    return policy
