"""Random valid structures, built forward so that every placement satisfies the four criteria.

A placement is kept only when the brick lies on the baseplate, overlaps nothing, touches a reference by a tau
of the skill set, and passes operability, observability (target in the new state, reference in the old) and
stability of the new state. The forward sequence reversed is a valid disassembly, so a plan exists for every
generated structure.
"""

from __future__ import annotations

import numpy as np

from brickcraft.bricks.library import get_brick_type
from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.tau import SkillSet
from brickcraft.reasoning.config import PlannerConfig, brick_boxes_m, camera_world
from brickcraft.reasoning.criteria import operability_blockers, visible_fraction
from brickcraft.reasoning.stability import analyze_stability

_COLORS = ["red", "yellow", "blue", "green", "orange", "azure", "lime", "white", "purple", "pink"]


def placement_ok(before: Structure, ref: Brick, tgt: Brick, config: PlannerConfig, skills: SkillSet,
                 eye: np.ndarray) -> bool:
    """True when placing ``tgt`` relative to ``ref`` on ``before`` is a valid step (the four criteria)."""
    x, y, z = tgt.pos
    dx, dy = tgt.footprint
    if x < 0 or y < 0 or z < 0 or x + dx > before.baseplate[0] or y + dy > before.baseplate[1]:
        return False
    cells = tgt.cells
    if any(cells & b.cells for b in before.bricks):
        return False
    if not skills.allows(ref, tgt):
        return False
    after = before.with_brick(tgt)
    boxes = brick_boxes_m(after)
    n = len(after)
    idx = np.arange(n)
    if len(operability_blockers(boxes, n - 1, idx, config)):
        return False
    if visible_fraction(boxes, n - 1, idx, eye, config.ray_grid) < config.visible_fraction:
        return False
    ri = after.ids.index(ref.id)
    if visible_fraction(boxes, ri, idx[:-1], eye, config.ray_grid) < config.visible_fraction:
        return False
    return analyze_stability(after, config.contact_models(), verdict_only=True).stable


def random_structure(n: int, seed: int, config: PlannerConfig | None = None,
                     baseplate: tuple[int, int] | None = None, p_2x4: float = 0.3, p_gap: float = 0.25,
                     name: str = "") -> Structure:
    """A random single-row (y = 0) wall of ``n`` Duplo bricks with a valid plan under ``config``.

    Built layer by layer, left to right: each candidate brick (2x4 with probability ``p_2x4``, random gaps
    with probability ``p_gap`` above layer 0) must stand on at least one stud of the layer below, and is kept only when its
    placement relative to a reference it interlocks with (or abuts) passes the four criteria. ``config`` must
    anchor the camera to the baseplate (the final extent is not known while generating); default: general T.
    ``baseplate`` defaults to (max(24, base width + 8), 24).
    """
    config = config or PlannerConfig(skills="general", camera_anchor="baseplate")
    if config.camera_anchor != "baseplate":
        raise ValueError("random_structure needs camera_anchor='baseplate' (the final extent is not known)")
    # a draw can leave a layer with nothing to stand on; it starts over from a stream derived from the seed (the
    # first try is the seed's own stream, so every structure that built before is unchanged)
    for attempt in range(20):
        rng = np.random.default_rng(seed if attempt == 0 else [seed, attempt])
        try:
            return _random_structure(n, seed, config, baseplate, p_2x4, p_gap, name, rng)
        except _Stuck as exc:
            last = exc
    raise RuntimeError(f"random_structure: no {n}-brick structure in 20 draws from seed {seed}: {last}")


class _Stuck(RuntimeError):
    pass


def _random_structure(n: int, seed: int, config: PlannerConfig, baseplate: tuple[int, int] | None, p_2x4: float,
                      p_gap: float, name: str, rng: np.random.Generator) -> Structure:
    width = 2 * int(np.ceil(n / 2.5)) + 2
    baseplate = baseplate or (max(24, width + 8), 24)
    skills = config.skill_set()
    t22, t24 = get_brick_type("duplo_2x2"), get_brick_type("duplo_2x4")
    eye, _ = camera_world(Structure((), baseplate), config)
    s = Structure((), baseplate, name or f"random_{n}_{seed}")
    x_start = int(rng.integers(0, 3))
    layer = 0
    while len(s) < n:
        if layer > 4 * n:
            raise _Stuck(f"only {len(s)} of {n} bricks")
        below = [b for b in s.bricks if b.pos[2] == layer - 1]
        if layer > 0 and not below:
            raise _Stuck(f"layer {layer - 1} is empty after {len(s)} bricks")
        lo = x_start if layer == 0 else min(b.pos[0] for b in below) - 1
        hi = x_start + width if layer == 0 else max(b.pos[0] + b.footprint[0] for b in below) + 1
        x = lo
        while x < hi and len(s) < n:
            if layer > 0 and rng.random() < p_gap:  # layer 0 stays contiguous (connected)
                x += int(rng.integers(1, 3))
                continue
            bt = t24 if rng.random() < p_2x4 else t22
            tgt = Brick(f"b{len(s) + 1}", bt, (x, 0, layer), 0, _COLORS[len(s) % len(_COLORS)])
            if len(s) == 0:
                s = s.with_brick(tgt)
                x += bt.length
                continue
            refs = [b for b in s.bricks if skills.allows(b, tgt)]
            refs.sort(key=lambda b: (b.pos[2] != layer - 1, b.id))
            if refs and (layer == 0 or any(r.pos[2] == layer - 1 for r in refs)) \
                    and placement_ok(s, refs[0], tgt, config, skills, eye):
                s = s.with_brick(tgt)
                x += bt.length
            else:
                x += 1
        layer += 1
    return s
