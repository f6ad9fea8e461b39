"""Opening checkpoint files: tensors and plain values only, and one clear message per way a file can be wrong.

Both checkpoint kinds of BrickCraft (diffusion policies, U-Net segmenters) are ``torch.save`` files of a plain
dict, read with ``torch.load(weights_only=True)`` so that no code named in a file ever runs. :func:`load_payload`
adds what a user needs when the file is not what the caller expects: a missing or empty file, a file that is not
a PyTorch checkpoint, one that names Python objects (refused unread), or a checkpoint of the other kind. Each is
a :class:`CheckpointError` whose message names the file and what was expected; the CLI reports it as bad input
(exit 2).

This module sits below the domain packages (it imports nothing from brickcraft; torch is imported on use).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Union

PathLike = Union[str, "os.PathLike[str]"]

POLICY_FORMAT = "brickcraft.diffusion_policy/1"
UNET_FORMAT = "brickcraft.unet_segmenter/1"
POLICY = f"a diffusion-policy checkpoint ({POLICY_FORMAT})"
UNET = f"a U-Net segmenter checkpoint ({UNET_FORMAT})"


class CheckpointError(ValueError):
    """A checkpoint file that cannot be used as the caller expects.

    Attributes:
        path: the file.
        problem: what is wrong with it.
        expected: what the caller expected it to hold.
    """

    #: The user's file is at fault, not the code: the CLI reports it as bad input (exit 2).
    bad_input = True

    def __init__(self, path: PathLike, problem: str, expected: str) -> None:
        self.path, self.problem, self.expected = Path(path), problem, expected
        super().__init__(f"checkpoint {self.path}: {problem}; expected {expected}")


class CheckpointNotFound(CheckpointError, FileNotFoundError):
    """No file at the path (also a ``FileNotFoundError``, for callers that catch that)."""


def kind_of(payload: Any) -> str:
    """What a loaded payload looks like, in words (for messages)."""
    if not isinstance(payload, dict):
        return f"a {type(payload).__name__}, not a checkpoint dict"
    fmt = payload.get("format")
    if fmt == POLICY_FORMAT:
        return "a diffusion-policy checkpoint"
    if fmt == UNET_FORMAT or (fmt is None and "channels" in payload and "state_dict" in payload):
        return "a U-Net segmenter checkpoint"  # the committed U-Net weights predate the format tag
    if fmt is not None:
        return f"a checkpoint of format {str(fmt)[:80]!r}"
    keys = ", ".join(sorted(str(k) for k in payload)[:8]) or "none"
    return f"a dict that is no BrickCraft checkpoint (keys: {keys})"


def _torch_refusal(exc: BaseException, head: bytes) -> str:
    """The reason a weights-only load gave up, shortened to the line that says it."""
    # Only a torch archive (zip) or a pickle stream can really name objects; in other bytes (text starting
    # with "c", say) the unpickler merely read something that looks like a GLOBAL opcode.
    if head.startswith((b"PK\x03\x04", b"\x80")):
        for line in str(exc).splitlines():
            if "GLOBAL" in line:
                return f"it names Python objects, which a weights-only load refuses unread ({line.strip()[:160]})"
    return "not a PyTorch checkpoint (a torch.save file)"


def load_payload(path: PathLike, expected: str, hint: str = "") -> dict[str, Any]:
    """``torch.load(path, weights_only=True)`` of a checkpoint dict, with a clear error for every bad file.

    Args:
        path: the checkpoint file.
        expected: what the caller wants, for messages (:data:`POLICY`, :data:`UNET`).
        hint: appended to the not-found message (e.g. how to make one).

    Returns:
        The payload dict (the caller checks its kind with :func:`kind_of` or its own format tag).

    Raises:
        CheckpointNotFound: no file at ``path``.
        CheckpointError: a folder, an empty file, not a torch file, a file naming Python objects, not a dict.
    """
    import pickle

    import torch

    p = Path(path)
    if not p.exists():
        raise CheckpointNotFound(p, "no such file" + (f" ({hint})" if hint else ""), expected)
    if p.is_dir():
        raise CheckpointError(p, "is a folder, not a file", expected)
    try:
        size = p.stat().st_size
    except OSError as exc:
        raise CheckpointError(p, f"cannot read: {exc.strerror or exc}", expected) from None
    if size == 0:
        raise CheckpointError(p, "empty file (0 bytes)", expected)
    try:
        payload = torch.load(p, map_location="cpu", weights_only=True)
    except pickle.UnpicklingError as exc:
        with open(p, "rb") as f:
            head = f.read(4)
        raise CheckpointError(p, _torch_refusal(exc, head), expected) from None
    except (EOFError, RuntimeError, KeyError, ValueError, TypeError, IndexError, UnicodeDecodeError,
            AttributeError, OverflowError) as exc:
        # what torch.load raises on a truncated archive, text, random bytes, a zip of something else
        raise CheckpointError(p, f"not a PyTorch checkpoint, or a truncated one ({type(exc).__name__})",
                              expected) from None
    except OSError as exc:
        raise CheckpointError(p, f"cannot read: {exc.strerror or exc}", expected) from None
    if not isinstance(payload, dict):
        raise CheckpointError(p, f"holds {kind_of(payload)}", expected)
    return payload
