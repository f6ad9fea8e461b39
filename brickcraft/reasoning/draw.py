"""Pictures: oblique box drawings of structures, plan steps, and the stability stress map (OpenCV).

Drawn with OpenCV rather than matplotlib: ``brickcraft plan`` writes one picture per step, and matplotlib's
import and figure machinery cost about 1 s for the castle, against a few milliseconds here. Every shape is
drawn anti-aliased and alpha-blended onto an 8-bit RGB canvas in painter's order; texts use OpenCV's Hershey
font, so labels are ASCII (other characters print as ``?``).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Mapping, Sequence

import cv2
import numpy as np

from brickcraft.atomic import atomic_path
from brickcraft.bricks.colors import rgb
from brickcraft.bricks.model import Brick, Structure

_OX, _OY = 0.45 * math.cos(math.radians(35)), 0.45 * math.sin(math.radians(35))
_SHIFT = 4  # sub-pixel bits for cv2 polygon coordinates
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_MAX_W, _MAX_H = 1400, 1000  # largest drawing area, px (big designs get a smaller scale, not a huge file)
_SCALE = 40.0  # px per stud

# ColorBrewer RdYlGn (11 classes), red to green; the stress map uses it reversed (0 green .. 1 red), as
# matplotlib's "RdYlGn_r", which interpolates the same anchors linearly.
_RDYLGN = ("a50026", "d73027", "f46d43", "fdae61", "fee08b", "ffffbf", "d9ef8b", "a6d96a", "66bd63", "1a9850",
           "006837")
_RDYLGN_RGB = np.array([[int(h[i:i + 2], 16) / 255 for i in (0, 2, 4)] for h in _RDYLGN])

Color = tuple[float, float, float]
# outline: (edge colour, width in points, "-" solid or "--" dashed), as matplotlib's edgecolor/linewidth/linestyle
Outline = tuple[Color, float, str]
_BLACK: Color = (0.0, 0.0, 0.0)
_PT = 110 / 72  # px per point (the old matplotlib pictures were saved at 110 dpi)


def stress_color(s: float) -> Color:
    """Colour of a stress score in [0, 1] on the reversed RdYlGn map (0 dark green, 0.5 pale yellow, 1 dark red)."""
    t = (1.0 - min(1.0, max(0.0, s))) * (len(_RDYLGN) - 1)
    i = min(int(t), len(_RDYLGN) - 2)
    f = t - i
    c = _RDYLGN_RGB[i] * (1 - f) + _RDYLGN_RGB[i + 1] * f
    return float(c[0]), float(c[1]), float(c[2])


def _proj(x: float, y: float, z: float) -> tuple[float, float]:
    """Oblique projection: x to the right, z (in stud units) up, y receding up-right."""
    return x + _OX * y, z + _OY * y


def _shade(c: Sequence[float], f: float) -> Color:
    return tuple(min(1.0, max(0.0, v * f)) for v in c)  # type: ignore[return-value]


def _ascii(text: str) -> str:
    return "".join(ch if " " <= ch <= "~" else "?" for ch in text)


def _c255(color: Sequence[float]) -> tuple[float, float, float]:
    return float(color[0]) * 255, float(color[1]) * 255, float(color[2]) * 255


class _Canvas:
    """A white 8-bit RGB image with anti-aliased drawing (coordinates in pixels, float).

    An opaque shape is drawn straight onto the image; a translucent one (``alpha < 1``) onto a copy of its box,
    which is then mixed back with weight ``alpha``: the "over" compositing of matplotlib's Agg, in OpenCV calls.
    """

    def __init__(self, width: int, height: int) -> None:
        self.img = np.full((height, width, 3), 255, dtype=np.uint8)

    def _box(self, pts: np.ndarray, pad: float) -> tuple[int, int, int, int] | None:
        h, w = self.img.shape[:2]
        x0 = max(0, int(math.floor(pts[:, 0].min() - pad)))
        y0 = max(0, int(math.floor(pts[:, 1].min() - pad)))
        x1 = min(w, int(math.ceil(pts[:, 0].max() + pad)) + 1)
        y1 = min(h, int(math.ceil(pts[:, 1].max() + pad)) + 1)
        return None if x1 <= x0 or y1 <= y0 else (x0, y0, x1, y1)

    def _draw(self, pts: np.ndarray, pad: float, alpha: float, draw: Callable[[np.ndarray, np.ndarray], None]
              ) -> None:
        """Call ``draw(image, offset)`` on the image (opaque) or on a copy of the box of ``pts`` (translucent)."""
        if alpha >= 1.0:
            draw(self.img, np.zeros(2))
            return
        box = self._box(pts, pad)
        if box is None or alpha <= 0.0:
            return
        x0, y0, x1, y1 = box
        roi = self.img[y0:y1, x0:x1]
        layer = roi.copy()
        draw(layer, np.array([x0, y0], dtype=np.float64))
        roi[...] = cv2.addWeighted(layer, alpha, roi, 1.0 - alpha, 0.0)

    def fill(self, pts: np.ndarray, color: Sequence[float], alpha: float = 1.0) -> None:
        """Fill the polygon ``pts`` (float[k, 2] px)."""
        def draw(img: np.ndarray, off: np.ndarray) -> None:
            q = np.round((pts - off) * (1 << _SHIFT)).astype(np.int32)
            cv2.fillPoly(img, [q], _c255(color), cv2.LINE_AA, _SHIFT)

        self._draw(pts, 2, alpha, draw)

    def stroke(self, pts: np.ndarray, color: Sequence[float], alpha: float = 1.0, width: float = 1.0,
               closed: bool = True, dashed: bool = False) -> None:
        """Draw the polyline ``pts`` (float[k, 2] px), solid or dashed, ``width`` px wide."""
        pieces = _dashes(pts, closed, 3.7 * width, 1.6 * width) if dashed else [pts]

        def draw(img: np.ndarray, off: np.ndarray) -> None:
            q = [np.round((p - off) * (1 << _SHIFT)).astype(np.int32) for p in pieces if len(p) >= 2]
            cv2.polylines(img, q, closed and not dashed, _c255(color), max(1, int(round(width))), cv2.LINE_AA,
                          _SHIFT)

        self._draw(pts, width + 2, alpha, draw)

    def text(self, x: float, y: float, text: str, scale: float, color: Sequence[float] = _BLACK,
             alpha: float = 1.0, align: str = "center") -> None:
        """Write ``text`` with its centre (``align="center"``) or left end (``"left"``) at (x, y) px."""
        text = _ascii(text)
        (tw, th), base = cv2.getTextSize(text, _FONT, scale, 1)
        left = x - tw / 2 if align == "center" else x
        org = np.array([round(left), round(y + th / 2)], dtype=np.float64)

        def draw(img: np.ndarray, off: np.ndarray) -> None:
            o = org - off
            cv2.putText(img, text, (int(o[0]), int(o[1])), _FONT, scale, _c255(color), 1, cv2.LINE_AA)

        self._draw(np.array([[org[0], org[1] - th], [org[0] + tw, org[1] + base]]), 2, alpha, draw)

    def paste(self, img: np.ndarray, x: int, y: int) -> None:
        """Copy ``img`` (8-bit RGB) with its top-left corner at (x, y), clipped to the canvas."""
        h, w = self.img.shape[:2]
        ph, pw = min(img.shape[0], h - y), min(img.shape[1], w - x)
        if ph > 0 and pw > 0:
            self.img[y:y + ph, x:x + pw] = img[:ph, :pw]


def _save_png(img: np.ndarray, path: Path) -> Path:
    """Write an 8-bit RGB image as PNG atomically (see :mod:`brickcraft.atomic`); OSError when it cannot."""
    with atomic_path(path) as tmp:
        # level 3: files the size of the old matplotlib ones for ~2 ms (OpenCV's default is faster, twice as big)
        if not cv2.imwrite(str(tmp), cv2.cvtColor(img, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_PNG_COMPRESSION, 3]):
            raise OSError(f"cannot write picture {path}")
    return path


def _dashes(pts: np.ndarray, closed: bool, on: float, off: float) -> list[np.ndarray]:
    """Split a polyline into dash pieces of length ``on`` separated by gaps ``off``; the pattern runs on
    across corners, as a dashed matplotlib edge does."""
    path = np.vstack([pts, pts[:1]]) if closed else pts
    pieces: list[np.ndarray] = []
    cur: list[np.ndarray] = [path[0]]
    drawing, left = True, on
    for a, b in zip(path[:-1], path[1:]):
        seg = float(np.hypot(*(b - a)))
        pos = 0.0
        while seg - pos > left:
            pos += left
            p = a + (b - a) * (pos / seg)
            if drawing:
                cur.append(p)
                pieces.append(np.array(cur))
            else:
                cur = [p]
            drawing = not drawing
            left = on if drawing else off
        left -= seg - pos
        if drawing:
            cur.append(b)
    if drawing and len(cur) >= 2:
        pieces.append(np.array(cur))
    return pieces


class _View:
    """The data-to-pixel map of a structure drawing: the oblique extents plus margins (the old axes limits)."""

    def __init__(self, structure: Structure, left: int, top: int, scale: float = _SCALE) -> None:
        us: list[float] = []
        vs: list[float] = []
        for b in structure.bricks:
            (x0, y0, z0), (x1, y1, z1) = b.box
            hz = b.type.height_m / b.type.pitch_m
            for p in ((x0, y0, z0 * hz), (x1, y1, z1 * hz), (x1, y0, z0 * hz), (x0, y1, z1 * hz)):
                u, v = _proj(*p)
                us.append(u)
                vs.append(v)
        if not us:  # no bricks: a small empty frame around the origin
            us, vs = [0.0], [0.0]
        self.u0, self.u1 = min(us) - 1, max(us) + 1
        self.v0, self.v1 = min(min(vs), 0) - 0.5, max(vs) + 1
        du, dv = self.u1 - self.u0, self.v1 - self.v0
        self.s = min(scale, _MAX_W / du, _MAX_H / dv)
        self.w, self.h = int(math.ceil(du * self.s)), int(math.ceil(dv * self.s))
        self.left, self.top = left, top

    def px(self, pts: Sequence[tuple[float, float]]) -> np.ndarray:
        """Data (u, v) points to pixel (x, y), v up."""
        a = np.asarray(pts, dtype=np.float64)
        return np.stack([self.left + (a[:, 0] - self.u0) * self.s, self.top + (self.v1 - a[:, 1]) * self.s], 1)


def draw_bricks(canvas: _Canvas, view: _View, bricks: list[Brick],
                colors: Mapping[str, Color] | None = None, alpha: Mapping[str, float] | None = None,
                outline: Mapping[str, Outline] | None = None, labels: bool = True) -> None:
    """Draw bricks as oblique boxes (front, top, right faces) in painter's order, the baseline at z = 0 over
    them and the id labels last (matplotlib's order: patches, then lines, then texts)."""
    colors = colors or {}
    alpha = alpha or {}
    outline = outline or {}
    texts = []
    for b in sorted(bricks, key=lambda b: (-b.pos[1], b.pos[2], b.pos[0])):
        (x0, y0, z0), (x1, y1, z1) = b.box
        hz = b.type.height_m / b.type.pitch_m
        z0, z1 = z0 * hz, z1 * hz
        c = colors.get(b.id, rgb(b.color))
        a = alpha.get(b.id, 1.0)
        ec, lw, ls = outline.get(b.id, (_BLACK, 0.6, "-"))
        faces = [
            ([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], 1.0),
            ([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], 1.15),
            ([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], 0.75),
        ]
        for pts, f in faces:
            poly = view.px([_proj(*p) for p in pts])
            canvas.fill(poly, _shade(c, f), a)
            canvas.stroke(poly, ec, a, lw * _PT, dashed=ls == "--")
        if labels:
            texts.append((view.px([_proj((x0 + x1) / 2, y0, (z0 + z1) / 2)])[0], b.id, max(a, 0.5)))
    # the baseline (z = 0) over the bricks, as matplotlib draws lines after patches; on a pixel row, crisp
    y = int(round(view.px([(0.0, 0.0)])[0, 1]))
    if 0 <= y < canvas.img.shape[0]:
        canvas.img[y, view.left:view.left + view.w] = 128
    scale = max(0.2, 0.38 * min(1.0, view.s / _SCALE))  # labels shrink with a big design's drawing
    for (x, y), text, a in texts:
        canvas.text(x, y, text, scale, alpha=a)


def _axes_box(canvas: _Canvas, view: _View) -> None:
    """The black frame around the drawing area (the old axes spines), one crisp pixel wide."""
    x0, y0, x1, y1 = view.left - 1, view.top - 1, view.left + view.w, view.top + view.h
    img = canvas.img
    img[y0, x0:x1 + 1] = img[y1, x0:x1 + 1] = 0.0
    img[y0:y1 + 1, x0] = img[y0:y1 + 1, x1] = 0.0


def _title_scale(text: str, width: int, scale: float = 0.45) -> float:
    """The font scale for a title, reduced until it fits in ``width`` px."""
    tw = cv2.getTextSize(_ascii(text), _FONT, scale, 1)[0][0]
    return scale if tw <= width else scale * width / tw


_PAD, _TITLE_H = 8, 26


def step_caption(plan, step_index: int) -> str:
    """The title of a step picture: ``step 5: b6 offset on b2 (tau [1, 0, 1, 0, 0, 0], fingers close along y)``."""
    from brickcraft.bricks.tau import skill_name

    step = plan.steps[step_index]
    tau = f"tau {step.tau.paper()}" if step.tau is not None else "placed by hand"
    words = {"stack": "on", "stack_offset": "offset on", "beside": "beside"}
    ref = (f" {words.get(skill_name(step.tau), 'relative to')} {step.ref.id}"
           if step.ref is not None and step.tau is not None else "")
    grasp = f", fingers close along {step.grasp_axis}" if getattr(step, "grasp_axis", None) else ""
    return f"step {step.step_id}: {step.tgt.id}{ref} ({tau}{grasp})"


def render_step_picture(plan, step_index: int) -> np.ndarray:
    """Picture of one plan step as 8-bit RGB: placed bricks, the reference (dashed) and the new target (thick),
    the rest of the design faint, the step's caption on top."""
    step = plan.steps[step_index]
    view = _View(plan.structure, _PAD, _TITLE_H)
    title = step_caption(plan, step_index)
    canvas = _Canvas(view.w + 2 * _PAD, view.h + _TITLE_H + _PAD)
    placed = {b.id for b in step.after.bricks}
    alpha = {b.id: (1.0 if b.id in placed else 0.12) for b in plan.structure.bricks}
    outline: dict[str, Outline] = {step.tgt.id: (_BLACK, 2.5, "-")}
    if step.ref is not None:
        outline[step.ref.id] = (_BLACK, 1.8, "--")
    draw_bricks(canvas, view, list(plan.structure.bricks), alpha=alpha, outline=outline)
    _axes_box(canvas, view)
    canvas.text(canvas.img.shape[1] / 2, _TITLE_H / 2, title, _title_scale(title, canvas.img.shape[1] - 4))
    return canvas.img


def save_step_picture(plan, step_index: int, path: str | Path) -> Path:
    """Write :func:`render_step_picture` to ``path`` (PNG, atomically)."""
    return _save_png(render_step_picture(plan, step_index), Path(path))


def _colorbar(height: int, label: str) -> np.ndarray:
    """The stress colour bar with ticks 0.0 .. 1.0 and its vertical label, 8-bit RGB ``height`` px tall."""
    bar_w, tick_w, label_w = 20, 40, 26
    canvas = _Canvas(6 + bar_w + tick_w + label_w, height)
    top, bot = 6, height - 6
    ts = np.linspace(1.0, 0.0, bot - top)
    grad = np.array([_c255(stress_color(t)) for t in ts]) + 0.5
    canvas.img[top:bot, 6:6 + bar_w] = grad.astype(np.uint8)[:, None, :]
    x0, x1 = 6 - 0.5, 6 + bar_w - 0.5
    canvas.stroke(np.array([[x0, top - 0.5], [x1, top - 0.5], [x1, bot - 0.5], [x0, bot - 0.5]]), _BLACK)
    for k in range(6):
        t = k / 5
        y = bot - 0.5 - t * (bot - top)
        canvas.stroke(np.array([[x1, y], [x1 + 4, y]]), _BLACK, closed=False)
        canvas.text(x1 + 7, y, f"{t:.1f}", 0.42, align="left")
    side = _Canvas(height, label_w)  # the label written horizontally, then turned a quarter left
    side.text(height / 2, label_w / 2, label, _title_scale(label, height - 4, 0.45))
    canvas.paste(cv2.rotate(side.img, cv2.ROTATE_90_COUNTERCLOCKWISE), 6 + bar_w + tick_w, 0)
    return canvas.img


def render_stability_picture(structure: Structure, stress: Mapping[str, float], title: str = "") -> np.ndarray:
    """Bricks coloured by stress score (0 green .. 1 red; above 1 or infeasible drawn dark red with a red
    outline), a colour bar on the right, 8-bit RGB."""
    colors: dict[str, Color] = {}
    outline: dict[str, Outline] = {}
    for b in structure.bricks:
        s = stress.get(b.id, 0.0)
        if not math.isfinite(s) or s > 1.0:
            colors[b.id] = (0.45, 0.0, 0.0)
            outline[b.id] = ((1.0, 0.0, 0.0), 2.0, "-")
        else:
            colors[b.id] = stress_color(s)
    view = _View(structure, _PAD, _TITLE_H, 1.2 * _SCALE)  # the old stress map was a larger figure
    bar = _colorbar(view.h + _TITLE_H, "stress (max joint utilization)")
    canvas = _Canvas(view.w + 2 * _PAD + bar.shape[1], view.h + _TITLE_H + _PAD)
    draw_bricks(canvas, view, list(structure.bricks), colors=colors, outline=outline)
    _axes_box(canvas, view)
    title = title or f"{structure.name}: stability"
    width = view.w + 2 * _PAD
    canvas.text(width / 2, _TITLE_H / 2, title, _title_scale(title, width - 4))
    canvas.paste(bar, width, 0)
    return canvas.img


def save_stability_picture(structure: Structure, stress: Mapping[str, float], path: str | Path,
                           title: str = "") -> Path:
    """Write :func:`render_stability_picture` to ``path`` (PNG, atomically)."""
    return _save_png(render_stability_picture(structure, stress, title), Path(path))
