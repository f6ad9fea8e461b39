"""Controls of the pixel pick (issue #16), measured beside it in ``recipes/eval_pick.yaml``.

* :class:`SurveyOnlyPick` (ablation): no close look; the grasp is planned on the pick-area camera's estimate,
  which a jittered camera puts centimetres off (what the wrist camera's look is worth).
* :class:`NullPick` (null): the same loop with the choice uninformed -- any upright brick of the area, drawn at
  random, whatever the type and colour asked (what identification is worth).
"""

from __future__ import annotations

import numpy as np

from brickcraft.perception.bricks_detect import BrickDetection
from brickcraft.skills.pixel_pick import Arm, PickOutcome, PixelPick, PixelPickConfig

VARIANTS = ("full", "survey_only", "null")


class SurveyOnlyPick(PixelPick):
    """:class:`PixelPick` without the close look: the survey's estimate and neighbours plan the grasp."""

    def survey(self, arm: Arm, out: PickOutcome) -> list[BrickDetection]:
        self._seen = super().survey(arm, out)
        return self._seen

    def close_look(self, arm: Arm, cand: BrickDetection, yaw: float, out: PickOutcome):
        others = [b.points_xy_m for b in self._seen if b is not cand]
        return cand, (np.concatenate(others) if others else np.zeros((0, 2)))


class NullPick(PixelPick):
    """:class:`PixelPick` that asks for nothing: a random upright brick of any type and colour (``seed``)."""

    def __init__(self, cfg: PixelPickConfig, calib, seed: int = 0) -> None:
        super().__init__(cfg, calib)
        self._rng = np.random.default_rng([int(seed), 404])

    def run(self, arm: Arm, btype: str, color: str | None = None, across: str | None = None) -> PickOutcome:
        seen = [b for b in self.survey(arm, PickOutcome(False, None, "")) if b.upright and b.type]
        if not seen:
            return super().run(arm, btype, color, across)
        b = seen[int(self._rng.integers(len(seen)))]
        return super().run(arm, b.type, b.color, across)


def make_pick(variant: str, cfg: PixelPickConfig, calib, seed: int = 0) -> PixelPick:
    """The pixel pick (``full``) or one of its controls."""
    if variant == "full":
        return PixelPick(cfg, calib)
    if variant == "survey_only":
        return SurveyOnlyPick(cfg, calib)
    if variant == "null":
        return NullPick(cfg, calib, seed)
    raise ValueError(f"unknown pick variant {variant!r} (one of {', '.join(VARIANTS)})")
