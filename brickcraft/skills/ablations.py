"""Input ablations of the learned skill (issue #15's controls): small declared steps on what the network reads.

Each ablation replaces one input of the BrickCraft variant before it reaches the observation history, leaving
the closed loop, the controller rules and the rest of the observation untouched, so its score next to the
unablated policy's measures how much the policy relies on that input:

* ``wrong_tau``: the step's tau is replaced by the tau of another skill of the paper's set T, relative to the
  same reference (:func:`wrong_tau`: stack -> stack_offset -> beside -> stack). The target's shape flags stay.
* ``blank_manual``: the situated manual (the workspace view the network reads) is replaced by a uniform grey
  image of the same size (:func:`blank_manual`), and so is the zoom view centred on it (a ``use_zoom``
  policy); the wrist view, proprioception and tau stay.
* ``blank_look``: the hand camera's window kept from the look pose (a ``zoom_source: look`` policy,
  :mod:`brickcraft.skills.look`) is replaced by the same grey image; everything else stays.

A policy takes them as a list of names (``policy.ablations=[wrong_tau]``), applied in that order.
"""

from __future__ import annotations

from typing import Any, Callable, Sequence

import numpy as np

from brickcraft.bricks.tau import skill_name

#: the grey level of the blank manual (uint8)
BLANK_LEVEL = 128


def wrong_tau(step: Any) -> list[int]:
    """The paper encoding of another skill's tau for ``step`` (a plan step with ``tau`` and ``ref``).

    stack (0, 0, 1) becomes stack_offset (+1 stud in x, one layer up); stack_offset becomes beside (the
    reference's own x extent over, same layer); beside (and any other) becomes stack. Grid units; dtheta 0.
    """
    tau = step.tau
    paper = list(tau.paper())
    name = skill_name(tau)
    if name == "stack":
        vec = [1, 0, 1, 0]
    elif name == "stack_offset":
        ref = step.ref
        extent = ref.type.length if ref is not None and int(ref.rot) % 2 == 0 else (
            ref.type.width if ref is not None else 2)
        vec = [int(extent), 0, 0, 0]
    else:
        vec = [0, 0, 1, 0]
    return vec + paper[4:]


def blank_manual(manual: np.ndarray) -> np.ndarray:
    """uint8[H,W,3] a uniform grey image of ``manual``'s shape (no reference, no structure, no hand)."""
    return np.full(np.asarray(manual).shape, BLANK_LEVEL, dtype=np.uint8)


#: name -> (which input it replaces, the replacement)
ABLATIONS: dict[str, tuple[str, Callable[..., Any]]] = {
    "wrong_tau": ("tau", wrong_tau),
    "blank_manual": ("manual", blank_manual),
    "blank_look": ("look", blank_manual),
}


def check_ablations(names: Sequence[str]) -> list[str]:
    """The ablation names as a list; ValueError naming an unknown one and the known ones."""
    if isinstance(names, str):
        names = [names] if names else []
    out = [str(n) for n in names]
    bad = [n for n in out if n not in ABLATIONS]
    if bad:
        raise ValueError(f"learned policy: unknown ablation(s) {bad}; known: {sorted(ABLATIONS)}")
    return out


class Ablations:
    """The declared ablation steps of one policy, applied to tau at reset and to the manual every cycle."""

    def __init__(self, names: Sequence[str] = ()) -> None:
        self.names = check_ablations(names)

    def tau(self, step: Any) -> np.ndarray:
        """int[6] the tau the network reads for ``step``."""
        out = np.asarray(step.tau.paper(), dtype=np.int64)
        for n in self.names:
            kind, fn = ABLATIONS[n]
            if kind == "tau":
                out = np.asarray(fn(step), dtype=np.int64)
        return out

    def _images(self, kind: str, image: np.ndarray) -> np.ndarray:
        for n in self.names:
            k, fn = ABLATIONS[n]
            if k == kind:
                image = fn(image)
        return image

    def manual(self, manual: np.ndarray) -> np.ndarray:
        """uint8[H,W,3] the workspace image the network reads in place of ``manual``."""
        return self._images("manual", manual)

    def look(self, window: np.ndarray) -> np.ndarray:
        """uint8[H,W,3] the look window the network reads in place of ``window``."""
        return self._images("look", window)

    def __bool__(self) -> bool:
        return bool(self.names)
