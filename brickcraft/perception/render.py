"""Reference rendering: the expected state of a plan step, seen from the nominal workspace camera.

The references are synthetic and plainer than the "physical" scene (as the paper's are): flat colours, each
brick a box with its studs (``createVisualShapeArray``), a plain baseplate, no robot, rendered by PyBullet's
TinyRenderer in a private DIRECT client. Masks come from the segmentation buffer. The same scene builder
(:class:`BrickScene`) also renders the randomized training / test scenes of :mod:`brickcraft.perception.scenes`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Iterable

import numpy as np

from brickcraft.bricks.model import Brick, Structure
from brickcraft.perception.depth_check import height_map_m
from brickcraft.perception.types import VisualReference
from brickcraft.sim.camera import CameraModel, Frame, Lighting, nominal_workspace_camera
from brickcraft.sim.geometry import (NOMINAL_OFFSET_STUDS, PLATE_ORIGIN_M, PLATE_STUDS, PLATE_THICKNESS_M,
                                     STUD_DIAMETER_M, STUD_HEIGHT_M, brick_pose_m)

#: The misplacements the post-condition's ranking check renders (name, (dx, dy) studs): one stud off either way
#: along x and y, two off along x (see ``verification.rank_placement``).
ALTERNATIVE_SHIFTS: tuple[tuple[str, tuple[int, int]], ...] = (
    ("x+1", (1, 0)), ("x-1", (-1, 0)), ("y+1", (0, 1)), ("y-1", (0, -1)), ("x+2", (2, 0)), ("x-2", (-2, 0)))

#: Brick colours (RGBA, 0..1) by name; unknown names fall back to grey.
BRICK_RGBA: dict[str, tuple[float, float, float, float]] = {
    "red": (0.80, 0.10, 0.10, 1.0),
    "yellow": (0.95, 0.78, 0.10, 1.0),
    "blue": (0.10, 0.30, 0.80, 1.0),
    "green": (0.10, 0.60, 0.20, 1.0),
    "orange": (0.95, 0.45, 0.05, 1.0),
    "white": (0.92, 0.92, 0.92, 1.0),
    "black": (0.10, 0.10, 0.10, 1.0),
    "lime": (0.60, 0.85, 0.10, 1.0),
    "purple": (0.50, 0.20, 0.60, 1.0),
}

#: The plain reference style: strong ambient light, a little diffuse shading so faces stay distinguishable.
PLAIN_LIGHT = Lighting(direction=(0.3, -0.8, 1.0), ambient=0.85, diffuse=0.25, specular=0.0)


def brick_rgba(color: str) -> tuple[float, float, float, float]:
    """RGBA of a colour name (grey for unknown names)."""
    return BRICK_RGBA.get(color, (0.6, 0.6, 0.6, 1.0))


class BrickScene:
    """A private PyBullet DIRECT client holding visual-only bodies (bricks, plate, boxes) for rendering.

    Use as a context manager or call :meth:`close`. Bodies are cleared with :meth:`clear`.
    """

    def __init__(self) -> None:
        import pybullet as p

        self.p = p
        self.cid = p.connect(p.DIRECT)
        self._shapes: dict[Any, int] = {}
        self._bodies: list[int] = []

    def __enter__(self) -> "BrickScene":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.cid is not None and self.cid >= 0:
            try:
                self.p.disconnect(physicsClientId=self.cid)
            except Exception:  # already gone
                pass
        self.cid = -1

    def clear(self) -> None:
        """Remove every body (visual shapes stay cached)."""
        for b in self._bodies:
            self.p.removeBody(b, physicsClientId=self.cid)
        self._bodies.clear()

    # --- shapes ---------------------------------------------------------------------------------------------
    def _brick_shape(self, brick: Brick, rgba: tuple[float, ...], studs: bool) -> int:
        bt = brick.type
        key = ("brick", bt.name, tuple(round(c, 4) for c in rgba), studs)
        if key in self._shapes:
            return self._shapes[key]
        p = self.p
        lx, ly, h = bt.size_m
        types = [p.GEOM_BOX]
        half = [[lx / 2, ly / 2, h / 2]]
        radii, lengths = [0.0], [0.0]
        frames = [[0.0, 0.0, 0.0]]
        if studs:
            scale = bt.pitch_m / 0.016
            for i in range(bt.length):
                for j in range(bt.width):
                    types.append(p.GEOM_CYLINDER)
                    half.append([0.0, 0.0, 0.0])
                    radii.append(STUD_DIAMETER_M / 2 * scale)
                    lengths.append(STUD_HEIGHT_M * scale)
                    frames.append([(i + 0.5) * bt.pitch_m - lx / 2, (j + 0.5) * bt.pitch_m - ly / 2,
                                   h / 2 + STUD_HEIGHT_M * scale / 2])
        sid = p.createVisualShapeArray(shapeTypes=types, halfExtents=half, radii=radii, lengths=lengths,
                                       rgbaColors=[list(rgba)] * len(types), visualFramePositions=frames,
                                       physicsClientId=self.cid)
        self._shapes[key] = sid
        return sid

    def _box_shape(self, half_extents: tuple[float, float, float], rgba: tuple[float, ...]) -> int:
        key = ("box", tuple(round(v, 5) for v in half_extents), tuple(round(c, 4) for c in rgba))
        if key not in self._shapes:
            self._shapes[key] = self.p.createVisualShape(self.p.GEOM_BOX, halfExtents=list(half_extents),
                                                         rgbaColor=list(rgba), physicsClientId=self.cid)
        return self._shapes[key]

    def _body(self, shape: int, pos_m, quat_xyzw=(0.0, 0.0, 0.0, 1.0)) -> int:
        b = self.p.createMultiBody(baseMass=0.0, baseCollisionShapeIndex=-1, baseVisualShapeIndex=shape,
                                   basePosition=list(map(float, pos_m)), baseOrientation=list(map(float, quat_xyzw)),
                                   physicsClientId=self.cid)
        self._bodies.append(b)
        return b

    # --- bodies ---------------------------------------------------------------------------------------------
    def add_brick(self, brick: Brick, offset_studs: tuple[int, int] = NOMINAL_OFFSET_STUDS,
                  rgba: tuple[float, ...] | None = None, studs: bool = True) -> int:
        """Add a brick at its grid pose; returns its body id."""
        pos, quat = brick_pose_m(brick, offset_studs)
        return self._body(self._brick_shape(brick, rgba or brick_rgba(brick.color), studs), pos, quat)

    def add_brick_at(self, brick: Brick, pos_m, quat_xyzw, rgba: tuple[float, ...] | None = None,
                     studs: bool = True) -> int:
        """Add a brick at a free world pose (body centre, as :func:`brick_pose_m`)."""
        return self._body(self._brick_shape(brick, rgba or brick_rgba(brick.color), studs), pos_m, quat_xyzw)

    def add_box(self, center_m, half_extents_m, rgba, quat_xyzw=(0.0, 0.0, 0.0, 1.0)) -> int:
        """Add a coloured box; returns its body id."""
        return self._body(self._box_shape(tuple(half_extents_m), tuple(rgba)), center_m, quat_xyzw)

    def add_baseplate(self, rgba=(0.55, 0.58, 0.60, 1.0)) -> int:
        """The baseplate as a flat slab (no studs) under the stud grid."""
        lx, ly = PLATE_STUDS[0] * 0.016, PLATE_STUDS[1] * 0.016
        c = PLATE_ORIGIN_M + np.array([lx / 2, ly / 2, -PLATE_THICKNESS_M / 2])
        return self.add_box(c, (lx / 2, ly / 2, PLATE_THICKNESS_M / 2), rgba)

    def add_table(self, rgba=(0.85, 0.85, 0.82, 1.0), half_m: float = 0.6) -> int:
        """A large table slab whose top is at z = 0."""
        return self.add_box((PLATE_ORIGIN_M[0] + 0.1, 0.0, -0.01), (half_m, half_m, 0.01), rgba)

    def render(self, camera: CameraModel, lighting: Lighting | None = None) -> Frame:
        """Render with TinyRenderer."""
        return camera.render(self.cid, renderer=self.p.ER_TINY_RENDERER, lighting=lighting)


def _brick_of(structure: Structure, which: Any) -> Brick | None:
    if which is None:
        return None
    if isinstance(which, Brick):
        return which
    if isinstance(which, str):
        return structure[which] if which in structure else None
    bid = getattr(which, "id", None) or getattr(which, "brick_id", None)
    return structure[bid] if bid is not None and bid in structure else None


@dataclass
class RenderConfig:
    """Reference-rendering settings.

    Attributes:
        width, height: image size (the nominal camera is built at this size unless one is given).
        studs: draw studs on the bricks.
        baseplate: draw the baseplate.
        plate_rgba: baseplate colour.
        background_rgba: table colour (None: no table, PyBullet's default background).
        uniform_color: draw every brick in this colour name instead of its own ("" keeps brick colours).
    """

    width: int = 96
    height: int = 96
    studs: bool = True
    baseplate: bool = True
    plate_rgba: tuple[float, float, float, float] = (0.55, 0.58, 0.60, 1.0)
    background_rgba: tuple[float, float, float, float] | None = (0.97, 0.97, 0.97, 1.0)
    uniform_color: str = ""


class ReferenceRenderer:
    """Renders :class:`VisualReference` for plan steps; keeps one private client open (call :meth:`close`)."""

    def __init__(self, cfg: RenderConfig | None = None) -> None:
        self.cfg = cfg or RenderConfig()
        self._scene: BrickScene | None = None

    def close(self) -> None:
        if self._scene is not None:
            self._scene.close()
            self._scene = None

    def __enter__(self) -> "ReferenceRenderer":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def scene(self) -> BrickScene:
        if self._scene is None:
            self._scene = BrickScene()
        return self._scene

    def _render_structure(self, structure: Structure, camera: CameraModel, offset_studs,
                          special: Iterable[str] = ()) -> tuple[Frame, dict[str, int]]:
        sc = self.scene
        sc.clear()
        cfg = self.cfg
        if cfg.background_rgba is not None:
            sc.add_table(cfg.background_rgba)
        if cfg.baseplate:
            sc.add_baseplate(cfg.plate_rgba)
        ids: dict[str, int] = {}
        for b in structure:
            rgba = brick_rgba(cfg.uniform_color) if cfg.uniform_color else None
            ids[b.id] = sc.add_brick(b, offset_studs, rgba=rgba, studs=cfg.studs)
        return sc.render(camera, PLAIN_LIGHT), ids

    def render_structure(self, structure: Structure, camera: CameraModel | None = None,
                         offset_studs: tuple[int, int] = NOMINAL_OFFSET_STUDS) -> tuple[Frame, dict[str, int]]:
        """Render a structure; returns the frame and brick id -> body id (for masks: ``frame.mask_of``)."""
        cam = camera or nominal_workspace_camera(self.cfg.width, self.cfg.height)
        return self._render_structure(structure, cam, offset_studs)

    def render_step(self, before: Structure, ref: Any, after: Structure | None = None, tgt: Any = None,
                    camera: CameraModel | None = None, offset_studs: tuple[int, int] = NOMINAL_OFFSET_STUDS,
                    step_id: int | str = 0,
                    alternatives: Iterable[tuple[str, tuple[int, int]]] = ALTERNATIVE_SHIFTS) -> VisualReference:
        """Render the expected state before (and after) a step.

        Args:
            before: the structure before the target brick is added.
            ref: the reference brick (Brick, brick id, or None for the baseplate).
            after: the structure with the target in place (None: no after render).
            tgt: the target brick (Brick or id); default: the brick of ``after`` missing from ``before``.
            camera: default the nominal workspace camera at the configured size.
            offset_studs: where the design's stud (0, 0) lies on the baseplate.
            step_id: copied into the result.
            alternatives: (name, (dx, dy)) target shifts in studs whose after-states are rendered too
                (``VisualReference.alt_after``; one render each, ~8 ms at 96 px); ``()``: none.
        """
        cam = camera or nominal_workspace_camera(self.cfg.width, self.cfg.height)
        frame, ids = self._render_structure(before, cam, offset_studs)
        ref_brick = _brick_of(before, ref)
        mask_str = frame.mask_of(ids.values()) if ids else np.zeros(frame.seg.shape, dtype=bool)
        mask_ref = frame.seg == ids[ref_brick.id] if ref_brick is not None and ref_brick.id in ids \
            else np.zeros(frame.seg.shape, dtype=bool)
        vr = VisualReference(rgb=frame.rgb, mask_str=mask_str, mask_ref=mask_ref, step_id=step_id,
                             brick_masks={bid: frame.seg == body for bid, body in ids.items()},
                             height_str=height_map_m(frame.depth_m, cam),
                             depth_str=np.asarray(frame.depth_m, np.float32))
        if after is not None:
            f2, ids2 = self._render_structure(after, cam, offset_studs)
            vr.rgb_after = f2.rgb
            vr.height_after = height_map_m(f2.depth_m, cam)
            vr.depth_after = np.asarray(f2.depth_m, np.float32)
            vr.mask_str_after = f2.mask_of(ids2.values()) if ids2 else np.zeros(f2.seg.shape, dtype=bool)
            tb = _brick_of(after, tgt)
            if tb is None:
                new = [b for b in after if b.id not in before]
                tb = new[0] if new else None
            vr.mask_tgt_after = (f2.seg == ids2[tb.id]) if tb is not None else np.zeros(f2.seg.shape, dtype=bool)
            if tb is not None:
                rest = after.without(tb.id)
                for name, (dx, dy) in alternatives:
                    moved = tb.moved((tb.pos[0] + int(dx), tb.pos[1] + int(dy), tb.pos[2]))
                    f3, ids3 = self._render_structure(rest.with_brick(moved), cam, offset_studs)
                    vr.alt_after[str(name)] = (f3.mask_of(ids3.values()), f3.seg == ids3[moved.id])
                    vr.alt_depth[str(name)] = np.asarray(f3.depth_m, np.float32)
        return vr

    def render_plan_step(self, step: Any, camera: CameraModel | None = None,
                         offset_studs: tuple[int, int] = NOMINAL_OFFSET_STUDS,
                         alternatives: Iterable[tuple[str, tuple[int, int]]] = ALTERNATIVE_SHIFTS) -> VisualReference:
        """Render a ``PlanStep``-like object (``step_id``, ``ref``, ``tgt``, ``before``, ``after``)."""
        for attr in ("before", "after"):
            if not hasattr(step, attr):
                raise TypeError(f"render_plan_step: {type(step).__name__} has no {attr!r} (need a PlanStep)")
        return self.render_step(step.before, getattr(step, "ref", None), step.after, getattr(step, "tgt", None),
                                camera, offset_studs, getattr(step, "step_id", 0), alternatives)

