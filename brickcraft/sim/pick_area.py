"""The pick area: a zone of the table in front of the baseplate where the bricks a plan needs lie scattered.

Issue #16. The bricks a plan needs (plus a few spares) lie flat at seeded random positions and yaws, never
overlapping, some close together, so that a pick must find the right one by type and colour and choose a grasp
whose fingers clear the neighbours. A layout is plain data (:class:`LayoutItem`: type, colour, x/y in metres,
yaw in radians), drawn by :func:`draw_layout` or read from a file by :func:`read_layout` (JSON or YAML, a list of
``{type, color, x_m, y_m, yaw_deg}``; see docs/pick.md). :func:`spawn_layout` puts a layout into a live world.

Where: :data:`PICK_AREA_CENTRE_M`, :data:`PICK_AREA_SIZE_M` -- the table on the workspace camera's side of the
baseplate (-y), out of that camera's view, so the assembly's situated manual is unchanged. A fixed top-down
*pick-area camera* (:func:`nominal_pick_camera`, jittered per trial like the workspace camera) looks at it; the
wrist camera gives the close look before the grasp. Both are in the calibration a skill may read.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from brickcraft.atomic import atomic_write_text
from brickcraft.bricks.colors import COLORS
from brickcraft.bricks.library import BRICK_TYPES, get_brick_type
from brickcraft.bricks.model import Brick
from brickcraft.sim.camera import CameraModel
from brickcraft.sim.geometry import PAD_THICKNESS_M, PAD_WIDTH_M, yaw_quat_xyzw

#: centre (x, y) of the pick area on the table (m): in front of the baseplate (its front edge is at y = -0.192)
PICK_AREA_CENTRE_M = (0.47, -0.32)
#: size (along x, along y) of the pick area (m)
PICK_AREA_SIZE_M = (0.36, 0.20)
#: colours the spares are drawn from (distinct under the trials' lighting; a design may use any colour)
SPARE_COLORS = ("red", "blue", "yellow", "green", "white", "orange")
#: brick id prefix of the bricks spawned from a layout (``pick_00``, ``pick_01``, ...)
ID_PREFIX = "pick_"


class LayoutError(ValueError):
    """A pick-area layout that cannot be used (names the item and what is wrong)."""


@dataclass(frozen=True)
class LayoutItem:
    """One brick of a pick-area layout: its type and colour names, centre x/y (m, world) and yaw (rad)."""

    type: str
    color: str
    x_m: float
    y_m: float
    yaw_rad: float

    def corners_m(self, grow_m: float = 0.0) -> np.ndarray:
        """float[4,2] corners of the footprint (grown by ``grow_m`` on every side)."""
        bt = get_brick_type(self.type)
        hx, hy = bt.length * bt.pitch_m / 2 + grow_m, bt.width * bt.pitch_m / 2 + grow_m
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        local = np.array([[hx, hy], [-hx, hy], [-hx, -hy], [hx, -hy]])
        return local @ np.array([[c, s], [-s, c]]) + np.array([self.x_m, self.y_m])

    def to_dict(self) -> dict[str, Any]:
        return {"type": self.type, "color": self.color, "x_m": round(self.x_m, 6), "y_m": round(self.y_m, 6),
                "yaw_deg": round(math.degrees(self.yaw_rad), 4)}


@dataclass
class PickAreaConfig:
    """How a pick area is laid out.

    Attributes:
        layout: ``scatter`` (drawn from the seed by :func:`draw_layout`) or the path of a layout file.
        spares: extra bricks besides the plan's (see :func:`draw_layout`).
        min_gap_m: least distance between two footprints.
        close_fraction: share of the bricks put close to an already placed one (gap ``min_gap_m`` to
            ``close_gap_m``: too close for the fingers on that side).
        close_gap_m: the upper gap of a close pair.
        margin_m: least distance of a footprint from the area's border.
        grasp_clearance_m, grasp_grow_m: every brick keeps at least one closing axis whose finger pads, pre-opened
            ``grasp_clearance_m`` wider than the brick on each side and grown by ``grasp_grow_m``, touch no
            neighbour (so that some top grasp exists, with room for the pick's estimation error).
        camera_pos_mm, camera_ang_deg: the pick-area camera's per-trial jitter.
    """

    layout: str = "scatter"
    spares: int = 3
    min_gap_m: float = 0.008
    close_fraction: float = 0.4
    close_gap_m: float = 0.016
    margin_m: float = 0.01
    grasp_clearance_m: float = 0.008
    grasp_grow_m: float = 0.006
    camera_pos_mm: float = 5.0
    camera_ang_deg: float = 2.0
    centre_m: tuple[float, float] = PICK_AREA_CENTRE_M
    size_m: tuple[float, float] = PICK_AREA_SIZE_M

    def bounds_m(self) -> tuple[float, float, float, float]:
        """(x_min, x_max, y_min, y_max) of the area."""
        (cx, cy), (sx, sy) = self.centre_m, self.size_m
        return cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2


def nominal_pick_camera(cfg: PickAreaConfig | None = None, size: int = 128) -> CameraModel:
    """The fixed top-down camera over the pick area (0.6 m above its centre, 40 deg field of view)."""
    cfg = cfg or PickAreaConfig()
    cx, cy = cfg.centre_m
    return CameraModel(eye_m=(cx, cy - 0.01, 0.60), target_m=(cx, cy, 0.0), up=(0.0, 1.0, 0.0), fov_deg=40.0,
                       width=size, height=size, near_m=0.05, far_m=2.0)


def _separating_gap(a: np.ndarray, b: np.ndarray) -> float:
    """The largest gap between two convex polygons along their edge normals (negative: they overlap)."""
    best = -math.inf
    for poly in (a, b):
        for i in range(len(poly)):
            e = poly[(i + 1) % len(poly)] - poly[i]
            n = np.array([-e[1], e[0]]) / (np.linalg.norm(e) + 1e-12)
            pa, pb = a @ n, b @ n
            best = max(best, pb.min() - pa.max(), pa.min() - pb.max())
    return float(best)


def footprint_gap_m(a: LayoutItem, b: LayoutItem) -> float:
    """A lower bound of the distance between two footprints (exact along a separating axis; < 0: overlap)."""
    return _separating_gap(a.corners_m(), b.corners_m())


def _apart(a: LayoutItem, b: LayoutItem, gap_m: float) -> bool:
    """True when the footprints of ``a`` and ``b`` are at least ``gap_m`` apart (cheap centre tests first)."""
    ta, tb = get_brick_type(a.type), get_brick_type(b.type)
    d = math.hypot(a.x_m - b.x_m, a.y_m - b.y_m)
    if d >= math.hypot(*ta.size_m[:2]) / 2 + math.hypot(*tb.size_m[:2]) / 2 + gap_m:
        return True
    if d < (ta.width * ta.pitch_m + tb.width * tb.pitch_m) / 2 + gap_m:
        return False
    return footprint_gap_m(a, b) >= gap_m


def pad_boxes(item: LayoutItem, yaw_rad: float, clearance_m: float, grow_m: float = 0.0) -> list[np.ndarray]:
    """The two finger pads' footprints float[4,2] at a top grasp of ``item`` closing along tool y at ``yaw_rad``,
    pre-opened ``clearance_m`` wider than the brick's width on each side, grown by ``grow_m``."""
    bt = get_brick_type(item.type)
    n = np.array([-math.sin(yaw_rad), math.cos(yaw_rad)])
    t = np.array([math.cos(yaw_rad), math.sin(yaw_rad)])
    c = np.array([item.x_m, item.y_m])
    lo = bt.width * bt.pitch_m / 2 + clearance_m - grow_m
    hi = bt.width * bt.pitch_m / 2 + clearance_m + PAD_THICKNESS_M + grow_m
    hw = PAD_WIDTH_M / 2 + grow_m
    return [np.array([c + s * lo * n + hw * t, c + s * hi * n + hw * t, c + s * hi * n - hw * t,
                      c + s * lo * n - hw * t]) for s in (1.0, -1.0)]


def graspable(item: LayoutItem, others: Iterable[LayoutItem], clearance_m: float, grow_m: float = 0.0) -> bool:
    """True when some closing axis of ``item`` (two for a square brick, the one across the width otherwise)
    leaves both pads clear of every other footprint."""
    bt = get_brick_type(item.type)
    axes = [item.yaw_rad, item.yaw_rad + math.pi / 2] if bt.length == bt.width else [item.yaw_rad]
    near = [o.corners_m() for o in others if math.hypot(o.x_m - item.x_m, o.y_m - item.y_m) < 0.12]
    return any(all(_separating_gap(box, poly) > 0 for box in pad_boxes(item, a, clearance_m, grow_m) for poly in near)
               for a in axes)


def check_layout(items: Iterable[LayoutItem], cfg: PickAreaConfig | None = None, where: str = "layout") -> list[
        LayoutItem]:
    """Validate a layout: known types and colours, finite numbers, inside the area, no two footprints closer than
    ``min_gap_m / 2``. Raises :class:`LayoutError` naming the first bad item."""
    cfg = cfg or PickAreaConfig()
    items = list(items)
    x0, x1, y0, y1 = cfg.bounds_m()
    for i, it in enumerate(items):
        if it.type not in BRICK_TYPES or get_brick_type(it.type).family != "duplo":
            raise LayoutError(f"{where}: item {i}: unknown or non-Duplo brick type {it.type!r} "
                              f"(known: {', '.join(n for n, t in BRICK_TYPES.items() if t.family == 'duplo')})")
        if it.color not in COLORS:
            raise LayoutError(f"{where}: item {i}: unknown colour {it.color!r}")
        if not all(math.isfinite(v) for v in (it.x_m, it.y_m, it.yaw_rad)):
            raise LayoutError(f"{where}: item {i}: x_m, y_m and yaw must be finite numbers")
        c = it.corners_m()
        if c[:, 0].min() < x0 or c[:, 0].max() > x1 or c[:, 1].min() < y0 or c[:, 1].max() > y1:
            raise LayoutError(f"{where}: item {i} ({it.type} at {it.x_m:.3f}, {it.y_m:.3f}) leaves the pick area "
                              f"x {x0:.3f}..{x1:.3f}, y {y0:.3f}..{y1:.3f}")
        for j in range(i):
            if footprint_gap_m(it, items[j]) < cfg.min_gap_m / 2:
                raise LayoutError(f"{where}: items {j} and {i} overlap or nearly touch (need a gap of "
                                  f"{cfg.min_gap_m / 2 * 1000:.0f} mm)")
    return items


def draw_layout(needed: Iterable[tuple[str, str]], seed: int, cfg: PickAreaConfig | None = None,
                restarts: int = 40, tries: int = 1500) -> list[LayoutItem]:
    """A seeded scatter of the ``needed`` (type, colour) bricks plus ``cfg.spares`` spares.

    A spare is a copy of a needed brick drawn at random (so that a retry finds another), or, while the area has
    fewer than four colours, a needed type in a new colour of :data:`SPARE_COLORS`. A share of the
    bricks (``close_fraction``) is put ``min_gap_m``..``close_gap_m`` from a placed one, on a random side. A draw
    that jams starts over (``restarts`` times, each from the same seed's stream). Raises :class:`LayoutError` when
    the bricks do not fit.
    """
    cfg = cfg or PickAreaConfig()
    rng = np.random.default_rng([int(seed), 16])
    want = list(needed)
    needed_list = list(want)
    types = sorted({t for t, _ in want}) or ["duplo_2x2", "duplo_2x4"]
    colors_in = {c for _, c in want}
    for k in range(cfg.spares):
        missing = [c for c in SPARE_COLORS if c not in colors_in]
        if missing and len(colors_in) < 4:  # at least four colours in the area
            want.append((str(types[k % len(types)]), missing[0]))
            colors_in.add(missing[0])
        elif needed_list:  # a copy of a needed brick: a retry finds another
            want.append(needed_list[int(rng.integers(len(needed_list)))])
        else:
            want.append((str(rng.choice(types)), str(rng.choice(SPARE_COLORS))))
    for _ in range(restarts):
        placed = _scatter(want, rng, cfg, tries)
        if placed is not None:
            return placed
    raise LayoutError(f"pick area: {len(want)} bricks do not fit in {cfg.size_m[0]:.2f} x {cfg.size_m[1]:.2f} m "
                      f"with {cfg.min_gap_m * 1000:.0f} mm gaps (seed {seed}); use fewer spares or a larger area")


def _scatter(want: list[tuple[str, str]], rng: np.random.Generator, cfg: PickAreaConfig,
             tries: int) -> list[LayoutItem] | None:
    """One sequential random placement of ``want`` (in a random order); None when a brick finds no place."""
    x0, x1, y0, y1 = cfg.bounds_m()
    m = cfg.margin_m
    placed: list[LayoutItem] = []
    for idx in rng.permutation(len(want)):
        t, c = want[idx]
        bt = get_brick_type(t)
        half = math.hypot(bt.length, bt.width) * bt.pitch_m / 2
        for _ in range(tries):
            yaw = float(rng.uniform(-math.pi, math.pi))
            if placed and rng.random() < cfg.close_fraction:  # next to a placed brick, on a random side
                nb = placed[int(rng.integers(len(placed)))]
                ang = float(rng.uniform(-math.pi, math.pi))
                nb_half = math.hypot(*get_brick_type(nb.type).size_m[:2]) / 2
                d = float(rng.uniform(0.5, 1.0)) * (half + nb_half) + cfg.min_gap_m
                x, y = nb.x_m + d * math.cos(ang), nb.y_m + d * math.sin(ang)
            else:
                x, y = float(rng.uniform(x0 + m + half / 2, x1 - m - half / 2)), \
                    float(rng.uniform(y0 + m + half / 2, y1 - m - half / 2))
            item = LayoutItem(t, c, x, y, yaw)
            x_new, y_new = x, y
            cs = item.corners_m()
            if cs[:, 0].min() < x0 + m or cs[:, 0].max() > x1 - m or cs[:, 1].min() < y0 + m or \
                    cs[:, 1].max() > y1 - m:
                continue
            near = [x for x in placed + [item] if math.hypot(x.x_m - x_new, x.y_m - y_new) < 0.12]
            if all(_apart(item, o, cfg.min_gap_m) for o in placed) and \
                    all(graspable(x, [o for o in placed + [item] if o is not x], cfg.grasp_clearance_m,
                                  cfg.grasp_grow_m) for x in near):
                placed.append(item)
                break
        else:
            return None
    return placed


def _item_from(raw: Any, i: int, where: str) -> LayoutItem:
    if not isinstance(raw, dict):
        raise LayoutError(f"{where}: item {i} must be a mapping with type, color, x_m, y_m, yaw_deg")
    need = {"type", "color", "x_m", "y_m"}
    missing = need - raw.keys()
    extra = raw.keys() - need - {"yaw_deg"}
    if missing or extra:
        raise LayoutError(f"{where}: item {i}: " + "; ".join(
            ([f"missing {', '.join(sorted(missing))}"] if missing else [])
            + ([f"unknown key(s) {', '.join(sorted(map(str, extra)))}"] if extra else [])))
    try:
        vals = [float(raw["x_m"]), float(raw["y_m"]), float(raw.get("yaw_deg", 0.0))]
    except (TypeError, ValueError):
        raise LayoutError(f"{where}: item {i}: x_m, y_m, yaw_deg must be numbers") from None
    if isinstance(raw["x_m"], bool) or isinstance(raw["y_m"], bool):
        raise LayoutError(f"{where}: item {i}: x_m, y_m must be numbers")
    return LayoutItem(str(raw["type"]), str(raw["color"]), vals[0], vals[1], math.radians(vals[2]))


def read_layout(path: str | Path, cfg: PickAreaConfig | None = None) -> list[LayoutItem]:
    """A layout file (``.json``, ``.yaml`` / ``.yml``): a list of ``{type, color, x_m, y_m, yaw_deg}``, or a
    mapping with that list under ``bricks``. Parsed as data only (``yaml.safe_load``), then :func:`check_layout`."""
    path = Path(path)
    if not path.is_file():
        raise LayoutError(f"pick-area layout {path}: no such file")
    text = path.read_text(encoding="utf-8")
    try:
        if path.suffix.lower() == ".json":
            data = json.loads(text)
        elif path.suffix.lower() in (".yaml", ".yml"):
            import yaml

            data = yaml.safe_load(text)
        else:
            raise LayoutError(f"pick-area layout {path}: unknown format (use .json, .yaml or .yml)")
    except (json.JSONDecodeError, ValueError) as exc:
        if isinstance(exc, LayoutError):
            raise
        raise LayoutError(f"pick-area layout {path}: cannot parse: {exc}") from None
    except Exception as exc:  # yaml.YAMLError
        raise LayoutError(f"pick-area layout {path}: cannot parse: {exc}") from None
    if isinstance(data, dict) and set(data) == {"bricks"}:
        data = data["bricks"]
    if not isinstance(data, list) or not data:
        raise LayoutError(f"pick-area layout {path}: expected a non-empty list of bricks")
    return check_layout([_item_from(r, i, str(path)) for i, r in enumerate(data)], cfg, str(path))


def write_layout(path: str | Path, items: Iterable[LayoutItem]) -> None:
    """Write a layout as JSON (the format :func:`read_layout` reads), atomically."""
    atomic_write_text(Path(path), json.dumps([it.to_dict() for it in items], indent=1) + "\n")


@dataclass
class PickArea:
    """A pick area set up in a live world (``world.pick_area``): its config, the nominal top-down camera the
    calibration hands the skills, the layout and the brick id of each item (``pick_00``, ..., layout order)."""

    config: PickAreaConfig
    nominal_camera: CameraModel
    items: list[LayoutItem]
    ids: list[str] = field(default_factory=list)
    spares: int = 0


def layout_for(needed: Iterable[tuple[str, str]], seed: int, cfg: PickAreaConfig) -> list[LayoutItem]:
    """The layout of ``cfg``: drawn from ``seed`` (``layout: scatter``) or read from the file ``cfg.layout``.

    A scatter that does not fit with ``cfg.spares`` spares is drawn with one spare fewer, down to none (a large
    design fills the area); the area's ``spares`` says how many it got. Raises :class:`LayoutError` when even the
    needed bricks alone do not fit."""
    if cfg.layout != "scatter":
        return read_layout(cfg.layout, cfg)
    return fit_layout(list(needed), seed, cfg)[0]


def fit_layout(needed: list[tuple[str, str]], seed: int, cfg: PickAreaConfig,
               grow_steps: int = 3) -> tuple[list[LayoutItem], PickAreaConfig]:
    """A scatter of ``needed`` and as many of ``cfg.spares`` spares as fit; when not even the needed bricks fit, the
    area grows 3 cm towards the workspace camera's side (away from the baseplate) up to ``grow_steps`` times.
    Returns the layout and the area it lies in (whose bounds the calibration then reports)."""
    area = cfg
    for step in range(grow_steps + 1):
        for spares in range(cfg.spares, -1, -1):
            try:
                items = draw_layout(needed, seed, replace(area, spares=spares), restarts=40 if spares == 0 else 8)
                return items, area
            except LayoutError:
                pass
        (cx, cy), (sx, sy) = area.centre_m, area.size_m
        area = replace(area, centre_m=(cx, cy - 0.015), size_m=(sx, sy + 0.03))
    raise LayoutError(f"pick area: the {len(needed)} bricks of the plan do not fit even in {area.size_m[0]:.2f} x "
                      f"{area.size_m[1]:.2f} m (seed {seed})")


def setup_pick_area(world, items: Iterable[LayoutItem], cfg: PickAreaConfig | None = None, seed: int = 0,
                    camera_size: int = 128) -> PickArea:
    """Lay ``items`` out in ``world``: free bricks lying flat (settled for 0.1 s), the pick-area camera jittered
    from ``seed``; visual distractors standing in the area are taken away (they belong to the workspace)."""
    cfg = cfg or PickAreaConfig()
    nominal = nominal_pick_camera(cfg, camera_size)
    rng = np.random.default_rng([int(seed), 61])
    world.sensing.pick_camera = nominal.jittered(rng, cfg.camera_pos_mm, cfg.camera_ang_deg)
    x0, x1, y0, y1 = cfg.bounds_m()
    for body in list(world.distractors):
        pos, _ = world.p.getBasePositionAndOrientation(body, physicsClientId=world.cid)
        if x0 - 0.03 <= pos[0] <= x1 + 0.03 and y0 - 0.03 <= pos[1] <= y1 + 0.03:
            world.p.removeBody(body, physicsClientId=world.cid)
            world.distractors.remove(body)
    area = PickArea(cfg, nominal, list(items))
    for k, it in enumerate(area.items):
        bt = get_brick_type(it.type)
        bid = f"{ID_PREFIX}{k:02d}"
        world.add_brick(Brick(bid, bt, (0, 0, 0), 0, it.color), locked=False,
                        pos_m=[it.x_m, it.y_m, bt.height_m / 2 + 0.0005], quat_xyzw=yaw_quat_xyzw(it.yaw_rad))
        area.ids.append(bid)
    world.step_physics(24)
    world.pick_area = area
    return area
