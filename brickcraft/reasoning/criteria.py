"""The four removal criteria: connectivity, observability (ray casts), operability (swept volume), stability.

The array functions work on ``boxes: float[N, 2, 3]`` (min, max corners in metres, world frame) and index
arrays, so the planner can evaluate them on any sub-state; the ``*_in`` helpers take a Structure and brick id.
"""

from __future__ import annotations

import numpy as np

from brickcraft.bricks.model import Structure
from brickcraft.bricks.tau import SkillSet, Tau
from brickcraft.reasoning.config import PlannerConfig, brick_boxes_m, camera_world

_EPS = 1e-7

# unit normals of the 6 faces and, per face, the two in-plane axes
_FACES = [(0, -1), (0, 1), (1, -1), (1, 1), (2, -1), (2, 1)]


def face_samples(box: np.ndarray, eye: np.ndarray, grid: int) -> np.ndarray:
    """Sample points float[M, 3] on the faces of ``box`` (float[2, 3]) that face ``eye``, nudged outward."""
    pts = []
    u = (np.arange(grid) + 0.5) / grid
    for axis, side in _FACES:
        coord = box[1, axis] if side > 0 else box[0, axis]
        if (eye[axis] - coord) * side <= 0:
            continue
        a, b = [k for k in range(3) if k != axis]
        ga, gb = np.meshgrid(box[0, a] + u * (box[1, a] - box[0, a]), box[0, b] + u * (box[1, b] - box[0, b]),
                             indexing="ij")
        p = np.empty((ga.size, 3))
        p[:, axis] = coord + side * 1e-5
        p[:, a] = ga.ravel()
        p[:, b] = gb.ravel()
        pts.append(p)
    return np.concatenate(pts) if pts else np.zeros((0, 3))


def segment_hits(eye: np.ndarray, pts: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """bool[M]: the segment eye -> pts[m] passes through any of ``boxes`` (float[K, 2, 3])."""
    if len(boxes) == 0 or len(pts) == 0:
        return np.zeros(len(pts), dtype=bool)
    d = pts - eye  # [M, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / d
        t1 = (boxes[None, :, 0, :] - eye) * inv[:, None, :]  # [M, K, 3]
        t2 = (boxes[None, :, 1, :] - eye) * inv[:, None, :]
    t1 = np.nan_to_num(t1, nan=-np.inf)
    t2 = np.nan_to_num(t2, nan=np.inf)
    tmin = np.minimum(t1, t2).max(axis=2)
    tmax = np.maximum(t1, t2).min(axis=2)
    hit = (tmax > np.maximum(tmin, 0.0) + 1e-12) & (tmin < 1.0 - 1e-9)
    return hit.any(axis=1)


def visible_fraction(boxes: np.ndarray, i: int, occluders: np.ndarray, eye: np.ndarray, grid: int = 3) -> float:
    """Fraction of brick ``i``'s camera-facing surface samples with a clear line of sight to ``eye``."""
    pts = face_samples(boxes[i], eye, grid)
    if len(pts) == 0:
        return 0.0
    occ = occluders[occluders != i]
    return float(1.0 - segment_hits(eye, pts, boxes[occ]).mean())


def swept_boxes(box: np.ndarray, config: PlannerConfig, axis: str | None = None) -> np.ndarray:
    """float[K, 2, 3]: the vertical swept volumes, up to the clearance height, of the brick, the two fingers
    closing along world ``axis`` (default ``config.grasp_axis``) and (with ``config.hand``, K = 4) the hand's palm
    box, which starts ``hand_above_grasp_m`` above the grasp point and rises with the hand by ``clearance_m``."""
    top = box[1, 2] + config.clearance_m
    body = np.array([[box[0, 0], box[0, 1], box[0, 2]], [box[1, 0], box[1, 1], top]])
    ax = 1 if (axis or config.grasp_axis) == "y" else 0
    other = 1 - ax
    centre = (box[0, other] + box[1, other]) / 2
    fingers = []
    for side in (0, 1):
        f = np.zeros((2, 3))
        if side == 0:
            f[0, ax], f[1, ax] = box[0, ax] - config.finger_thickness_m, box[0, ax]
        else:
            f[0, ax], f[1, ax] = box[1, ax], box[1, ax] + config.finger_thickness_m
        f[0, other], f[1, other] = centre - config.finger_width_m / 2, centre + config.finger_width_m / 2
        f[0, 2], f[1, 2] = box[1, 2] - config.finger_depth_m, top
        fingers.append(f)
    if config.hand:
        palm = np.zeros((2, 3))
        mid = (box[0] + box[1]) / 2
        palm[0, ax], palm[1, ax] = mid[ax] - config.hand_half_along_m, mid[ax] + config.hand_half_along_m
        palm[0, other], palm[1, other] = mid[other] - config.hand_half_across_m, mid[other] + config.hand_half_across_m
        palm[0, 2] = box[1, 2] - config.grasp_below_top_m + config.hand_above_grasp_m
        palm[1, 2] = max(top, palm[0, 2]) + config.clearance_m
        fingers.append(palm)
    return np.stack([body, *fingers])


def operability_blockers(boxes: np.ndarray, i: int, others: np.ndarray, config: PlannerConfig,
                         axis: str | None = None) -> np.ndarray:
    """Indices (among ``others``) of bricks the swept volume of brick ``i`` and the fingers closing along world
    ``axis`` (default ``config.grasp_axis``) would hit."""
    occ = others[others != i]
    if len(occ) == 0:
        return occ
    sw = swept_boxes(boxes[i], config, axis)  # [K, 2, 3]
    ob = boxes[occ]  # [K, 2, 3]
    inter = (np.minimum(sw[:, None, 1, :], ob[None, :, 1, :]) - np.maximum(sw[:, None, 0, :], ob[None, :, 0, :]))
    hit = (inter > _EPS).all(axis=2).any(axis=0)
    return occ[hit]


def grasp_axes_of(boxes: np.ndarray, i: int, config: PlannerConfig) -> tuple[str, ...]:
    """The closing axes brick ``i`` may be grasped along (:meth:`PlannerConfig.grasp_axes` of its footprint)."""
    ext = boxes[i, 1] - boxes[i, 0]
    return config.grasp_axes((float(ext[0]), float(ext[1])))


def grasp_choice(boxes: np.ndarray, i: int, others: np.ndarray, config: PlannerConfig
                 ) -> tuple[str | None, list[tuple[str, np.ndarray]]]:
    """(the first closing axis whose fingers and hand clear ``others``, []) or (None, the blockers per axis)."""
    blocked = []
    for a in grasp_axes_of(boxes, i, config):
        blk = operability_blockers(boxes, i, others, config, a)
        if len(blk) == 0:
            return a, []
        blocked.append((a, blk))
    return None, blocked


def reference_candidates(structure: Structure, skills: SkillSet, prefer: frozenset = frozenset()) -> list[list[int]]:
    """For each brick index, the indices of bricks it may be placed relative to (rel in T), nearest first
    (``prefer``: canonical taus whose references come first)."""
    bricks = structure.bricks
    n = len(bricks)
    lo = np.array([b.box[0] for b in bricks])
    hi = np.array([b.box[1] for b in bricks])
    out: list[list[int]] = []
    m = int(getattr(skills, "reach", 0))  # the reach set's references may stand apart
    for t in range(n):
        near = np.nonzero((lo[:, 0] <= hi[t, 0] + m) & (hi[:, 0] >= lo[t, 0] - m) & (lo[:, 1] <= hi[t, 1] + m)
                          & (hi[:, 1] >= lo[t, 1] - m) & (np.abs(lo[:, 2] - lo[t, 2]) <= 1))[0]
        cand = [int(r) for r in near if r != t and skills.allows(bricks[r], bricks[t])]
        # prefer a reference whose tau is in ``prefer`` (a skill set being grown), then a stacking reference
        # (below), then beside, then the rest; design order breaks ties
        cand.sort(key=lambda r: (bool(prefer) and Tau.between(bricks[r], bricks[t]).canonical() not in prefer,
                                 -(bricks[t].pos[2] - bricks[r].pos[2]), r))
        out.append(cand)
    return out


def nearest_tau(structure: Structure, target_id: str, skills: SkillSet, present: list[str] | None = None) -> str:
    """Human-readable nearest miss: the encoding from the closest present brick, e.g. ``[3,0,0,0] from b2``."""
    tgt = structure[target_id]
    best = None
    for b in structure.bricks:
        if b.id == target_id or (present is not None and b.id not in present):
            continue
        tau = Tau.between(b, tgt)
        if skills.taus:
            d = min(sum(abs(a - c) for a, c in zip(tau.vector, t.vector)) for t in skills.taus)
        else:
            d = sum(abs(v) for v in tau.vector[:3])
        key = (d, sum(abs(v) for v in tau.vector[:3]), b.id)
        if best is None or key < best[0]:
            best = (key, tau, b.id)
    if best is None:
        return "no other brick"
    t = best[1]
    v = t.vector
    shapes = "" if (t.ref_shape, t.tgt_shape) == ("2x2", "2x2") else f" ({t.ref_shape} -> {t.tgt_shape})"
    return f"[{v[0]},{v[1]},{v[2]},{v[3]}]{shapes} from {best[2]}"


# ------------------------------------------------------------------------------- structure-level helpers
def _idx(structure: Structure, ids) -> np.ndarray:
    order = {b.id: i for i, b in enumerate(structure.bricks)}
    return np.array([order[i] for i in ids], dtype=int)


def observable_in(structure: Structure, brick_id: str, config: PlannerConfig | None = None,
                  camera_structure: Structure | None = None) -> float:
    """Visible fraction of ``brick_id`` in ``structure`` (camera placed for ``camera_structure``)."""
    config = config or PlannerConfig()
    boxes = brick_boxes_m(structure)
    eye, _ = camera_world(camera_structure or structure, config)
    i = int(_idx(structure, [brick_id])[0])
    return visible_fraction(boxes, i, np.arange(len(structure)), eye, config.ray_grid)


def operable_in(structure: Structure, brick_id: str, config: PlannerConfig | None = None,
                axis: str | None = None) -> list[str]:
    """Ids of the bricks that block the grasp / vertical removal of ``brick_id`` with the fingers closing along
    ``axis`` (default ``config.grasp_axis``; a plan step's ``grasp_axis``) — empty: operable."""
    config = config or PlannerConfig()
    boxes = brick_boxes_m(structure)
    i = int(_idx(structure, [brick_id])[0])
    return [structure.bricks[k].id for k in operability_blockers(boxes, i, np.arange(len(structure)), config, axis)]


def references_in(structure: Structure, brick_id: str, skills: SkillSet) -> list[str]:
    """Ids of bricks in ``structure`` that ``brick_id`` may be placed relative to."""
    tgt = structure[brick_id]
    return [b.id for b in structure.bricks if b.id != brick_id and skills.allows(b, tgt)]
