"""Self-describing policy checkpoints: config + weights + EMA + normalizers + signatures, written atomically.

Read with ``torch.load(weights_only=True)`` (:func:`brickcraft.checkpoint_io.load_payload`): no code in a file
runs. Every way a file can be wrong (missing, empty, not a torch file, a U-Net checkpoint, a config or weights
that do not fit) is a :class:`~brickcraft.checkpoint_io.CheckpointError` naming the file and what was expected.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import torch

from brickcraft.atomic import atomic_path
from brickcraft.checkpoint_io import POLICY, POLICY_FORMAT, CheckpointError, kind_of, load_payload

from .config import DiffusionPolicyConfig, config_diff, config_from_dict, config_to_dict, signature
from .policy import DiffusionPolicy

FORMAT = POLICY_FORMAT


class CheckpointConfigMismatch(ValueError):
    """A checkpoint's embedded config differs from the one a recipe expects."""

    #: The recipe and the checkpoint disagree: bad input at the CLI (exit 2).
    bad_input = True

    def __init__(self, path: Path, diff: dict[str, tuple[Any, Any]], trained_preset: str = "") -> None:
        self.path, self.diff = path, diff
        lines = [f"  {k}: checkpoint={a!r} expected={b!r}" for k, (a, b) in diff.items()]
        hint = f"\n  the checkpoint was trained with preset {trained_preset!r}: pass policy.preset={trained_preset}" \
            if trained_preset else ""
        super().__init__(f"checkpoint {path} was trained with a different policy config; differing keys: "
                         f"{', '.join(diff)}\n" + "\n".join(lines) + hint)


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
    return _atomic_save(payload, path)


def _atomic_save(payload: dict[str, Any], path: Path) -> Path:
    """``torch.save`` through :func:`brickcraft.atomic.atomic_path`: a reader never sees half a file, and the
    file gets the usual permissions."""
    with atomic_path(path) as tmp:
        torch.save(payload, tmp)
    return path


def read_checkpoint(path: str | Path) -> dict[str, Any]:
    """The raw payload of a policy checkpoint (tensors and plain values only; no code is unpickled).

    Raises:
        CheckpointError: naming the file, for a missing (``CheckpointNotFound``), empty, non-torch file, or a
            checkpoint of another kind (e.g. a U-Net segmenter's).
    """
    path = Path(path)
    payload = load_payload(path, POLICY, hint="recipes/train.yaml writes one")
    if payload.get("format") != FORMAT:
        raise CheckpointError(path, f"this is {kind_of(payload)}", POLICY)
    for key, kind in (("config", dict), ("state_dict", dict)):
        if not isinstance(payload.get(key), kind):
            raise CheckpointError(path, f"its {key!r} entry is missing or not a {kind.__name__}", POLICY)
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
        # a field added after the checkpoint was written takes its default (how that checkpoint was trained)
        diff = config_diff(config_to_dict(config_from_dict(DiffusionPolicyConfig, stored)), expected)
        if diff:
            raise CheckpointConfigMismatch(path, diff, str((payload.get("extra") or {}).get("preset") or ""))
    if signature(stored) != payload.get("config_signature"):
        raise CheckpointError(path, "its config signature does not match its config (a corrupted or edited "
                              "file)", POLICY)
    try:
        policy = DiffusionPolicy(config_from_dict(DiffusionPolicyConfig, stored))
    except (ValueError, TypeError, KeyError) as exc:
        raise CheckpointError(path, f"its config does not build a policy with this code ({exc})", POLICY) from None
    state = payload["state_dict"]
    try:
        if payload.get("inference_only"):
            state = _expand_inference_state(state, policy)
        policy.load_state_dict(state)
    except (RuntimeError, ValueError, KeyError, AttributeError) as exc:
        first = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(path, f"its weights do not fit the policy its config describes ({first})",
                              POLICY) from None
    policy.data_signature = payload.get("data_signature", "")
    policy.checkpoint_extra = payload.get("extra", {})
    policy.eval()
    return policy


_EMA_PREFIX = "ema.averaged."


def _expand_inference_state(state: dict[str, torch.Tensor], policy: DiffusionPolicy) -> dict[str, torch.Tensor]:
    """An inference-only state (EMA weights, maybe float16) -> a full state_dict (``nets`` := the EMA weights)."""
    full = policy.state_dict()
    out: dict[str, torch.Tensor] = {}
    for key, ref in full.items():
        src = key
        if key.startswith("nets."):
            src = _EMA_PREFIX + key[len("nets."):] if policy.ema is not None else "nets." + key[len("nets."):]
        if src not in state:
            raise ValueError(f"inference-only checkpoint lacks {src!r} (needed for {key!r})")
        out[key] = state[src].to(ref.dtype)
    return out


def export_inference_checkpoint(src: str | Path, dst: str | Path, half: bool = True) -> Path:
    """Write a small inference-only copy of the checkpoint ``src`` to ``dst``, atomically.

    Keeps the config, signatures, normalizers, the weights inference uses (the EMA average when enabled, else
    ``nets``; floating tensors as float16 when ``half``) and ``extra`` without optimiser / LR-schedule state.
    :func:`load_checkpoint` reads it like any other checkpoint (the training weights become the EMA ones), so
    it serves inference and evaluation, not resuming.
    """
    payload = read_checkpoint(src)
    if payload.get("inference_only"):
        raise ValueError(f"{src} is already an inference-only checkpoint")
    state = payload["state_dict"]
    has_ema = any(k.startswith(_EMA_PREFIX) for k in state)
    keep: dict[str, torch.Tensor] = {}
    for key, value in state.items():
        if key.startswith("nets.") and has_ema:
            continue  # the EMA copy is what inference uses
        if half and value.is_floating_point() and "normalizer" not in key:
            value = value.to(torch.float16)
        keep[key] = value
    extra = {k: v for k, v in payload.get("extra", {}).items() if k not in ("optimizer", "lr_schedule")}
    slim = {**payload, "state_dict": keep, "extra": extra, "inference_only": True,
            "weights_dtype": "float16" if half else "float32", "exported_from": Path(src).name}
    return _atomic_save(slim, Path(dst))

