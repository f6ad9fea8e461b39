"""Find loose bricks on the table from one RGB-D view: segment, estimate each brick's pose, type and colour.

Issue #16 (the pick from pixels). Classical, chosen by measurement (docs/pick.md): the bricks in the pick area
stand out of the table plane by a known height, so depth separates them far more reliably than colour does.
For one view (the top-down pick-area camera, or the wrist camera's close look) and its camera model (fixed
calibration, or the hand-eye calibration at the proprioceptive pose):

1. every pixel is back-projected to the world (:func:`backproject_image`); the table plane is fitted to the
   lowest pixels of the area (a jittered camera tilts it: the fit absorbs that);
2. pixels more than ``min_height_m`` above that plane are brick pixels; their 8-connected components are the
   candidates (:func:`detect_bricks`);
3. per component, the top band (points within ``band_m`` of its top) gives the footprint (a minimum-area
   rectangle of its world x/y points, grown by half a pixel on each side), the centre (the rectangle's: the band's
   mean leans towards the camera, where perspective samples the face more densely), the yaw (the rectangle's long
   axis, modulo 90 deg for a square footprint, 180 deg otherwise), the type (the nearest Duplo footprint, if within
   ``size_tol_m``) and whether it stands upright (top at one brick height);
4. the colour: every horizontal face is lit alike, so the table's median RGB in the same view over its known
   colour gives the shading; the palette colour whose shaded (and, like the camera, saturated) rendering is
   nearest the band's median RGB wins.

Nothing here reads simulator state: the inputs are the rendered RGB and depth, a camera model and calibration.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from brickcraft.bricks.colors import COLORS, rgb
from brickcraft.bricks.library import BRICK_TYPES
from brickcraft.sim.camera import RENDER_PIXEL_UV, CameraModel

#: the table's known colour (fixed calibration: the colour the white balance is taken against)
TABLE_RGB = (0.75, 0.65, 0.5)
#: the renderer's pixel sampling (measured; see :data:`brickcraft.sim.camera.RENDER_PIXEL_UV`)
PIXEL_CENTRE = RENDER_PIXEL_UV
#: the Duplo types the pick looks for, by footprint
DUPLO_TYPES = tuple(n for n, t in BRICK_TYPES.items() if t.family == "duplo")


@dataclass
class DetectConfig:
    """Thresholds of :func:`detect_bricks` (metres, pixels)."""

    min_height_m: float = 0.012
    band_m: float = 0.009
    min_pixels: int = 12
    size_tol_m: float = 0.012
    upright_top_m: tuple[float, float] = (0.015, 0.029)
    area_margin_m: float = 0.03


@dataclass
class BrickDetection:
    """One brick seen on the table.

    Attributes:
        type: the nearest Duplo type by footprint, or None when the footprint matches none (a fallen brick, two
            bricks merged, something else).
        color: the nearest palette colour.
        pos_m: float[3] body centre estimate (x, y from the top band; z from the table plane + half a height).
        yaw_rad: the long axis' yaw, modulo the footprint's symmetry (pi/2 square, pi otherwise), in (-p/2, p/2].
        size_m: (long, short) footprint side lengths measured.
        top_m: top height above the table (the stud tops).
        upright: the top is at one brick height (not fallen over on a side).
        truncated: the component touches the image border (part of it may be out of view: its footprint,
            type and centre are not to be trusted).
        pixels: component size in pixels.
        mask: bool[H,W] of the component.
        points_xy_m: float[N,2] world x/y of all the component's pixels (obstacles for a grasp check).
    """

    type: str | None
    color: str
    pos_m: np.ndarray
    yaw_rad: float
    size_m: tuple[float, float]
    top_m: float
    upright: bool
    pixels: int
    mask: np.ndarray = field(repr=False)
    points_xy_m: np.ndarray = field(repr=False)
    albedo: tuple[float, float, float] = (0.0, 0.0, 0.0)
    truncated: bool = False

    def describe(self) -> str:
        kind = self.type or "unknown footprint"
        return (f"{self.color} {kind} at ({self.pos_m[0]:.3f}, {self.pos_m[1]:.3f}) yaw "
                f"{math.degrees(self.yaw_rad):.0f} deg{'' if self.upright else ' (fallen over)'}")


@dataclass
class Detections:
    """Every brick of one view, the table's fitted plane and the compute time (s)."""

    bricks: list[BrickDetection]
    table_rgb: np.ndarray
    plane: np.ndarray  # z = a x + b y + c
    seconds: float = 0.0
    height_m: np.ndarray | None = field(default=None, repr=False)
    points_m: np.ndarray | None = field(default=None, repr=False)


def backproject_image(depth_m: np.ndarray, camera: CameraModel) -> np.ndarray:
    """World points float[H,W,3] of every pixel centre at its depth (along the view axis)."""
    depth = np.asarray(depth_m, dtype=np.float64)
    h, w = depth.shape
    cam = camera if (camera.width, camera.height) == (w, h) else camera.resized(w, h)
    k = cam.intrinsics()
    u = np.arange(w) + PIXEL_CENTRE[0]
    v = np.arange(h) + PIXEL_CENTRE[1]
    xc = (u[None, :] - k[0, 2]) / k[0, 0] * depth
    yc = -(v[:, None] - k[1, 2]) / k[1, 1] * depth
    inv = np.linalg.inv(cam.view_4x4())
    pts = np.stack([xc, yc, -depth], axis=-1) @ inv[:3, :3].T + inv[:3, 3]
    return pts


def palette(names) -> dict[str, np.ndarray]:
    """Colour name -> albedo float[3] for the names given (all known colours when None)."""
    return {n: np.asarray(rgb(n), dtype=float) for n in (names if names is not None else COLORS)}


def classify_color(observed: np.ndarray, shade: np.ndarray, colors: dict[str, np.ndarray]) -> str:
    """The palette colour whose rendering under ``shade`` (per channel, the table's observed / known colour) is
    nearest the ``observed`` RGB (0..1); clipped at 1 as a camera saturates, so a white brick in bright light
    stays white rather than passing for light grey."""
    names = list(colors)
    d = [float(np.linalg.norm(np.clip(colors[n] * shade, 0.0, 1.0) - observed)) for n in names]
    return names[int(np.argmin(d))]


def _fit_table(pts: np.ndarray, valid: np.ndarray, table_z: float) -> np.ndarray:
    """Plane (a, b, c) with z = a x + b y + c through the table pixels (the low ones among ``valid``)."""
    p = pts[valid]
    if len(p) < 20:
        return np.array([0.0, 0.0, table_z])
    sel = np.abs(p[:, 2] - table_z) < 0.03
    coef = np.array([0.0, 0.0, table_z])
    for _ in range(3):
        q = p[sel]
        if len(q) < 20:
            break
        a = np.c_[q[:, 0], q[:, 1], np.ones(len(q))]
        coef = np.linalg.lstsq(a, q[:, 2], rcond=None)[0]
        r = p[:, 2] - (coef[0] * p[:, 0] + coef[1] * p[:, 1] + coef[2])
        sel = np.abs(r) < 0.004
    return coef


def _type_of(long_m: float, short_m: float, tol_m: float) -> str | None:
    best, err = None, math.inf
    for name in DUPLO_TYPES:
        bt = BRICK_TYPES[name]
        e = max(abs(long_m - bt.length * bt.pitch_m), abs(short_m - bt.width * bt.pitch_m))
        if e < err:
            best, err = name, e
    return best if err <= tol_m else None


def detect_bricks(rgb_img: np.ndarray, depth_m: np.ndarray, camera: CameraModel, table_z_m: float = 0.0,
                  area_m: tuple[float, float, float, float] | None = None, colors=None,
                  cfg: DetectConfig | None = None) -> Detections:
    """Every brick standing out of the table in one RGB-D view (see the module docstring).

    Args:
        rgb_img: uint8[H,W,3]; depth_m: float[H,W] along the view axis; camera: the view's camera model.
        table_z_m: the table's nominal height (calibration); the fitted plane refines it.
        area_m: (x_min, x_max, y_min, y_max): only pixels over this part of the table (grown by
            ``cfg.area_margin_m``) count; None: the whole view.
        colors: the kit's palette (colour names); None: every known colour.
    """
    cfg = cfg or DetectConfig()
    t0 = time.perf_counter()
    pts = backproject_image(depth_m, camera)
    far = np.asarray(depth_m) >= 0.99 * camera.far_m
    valid = ~far
    if area_m is not None:
        x0, x1, y0, y1 = area_m
        m = cfg.area_margin_m
        valid &= (pts[..., 0] >= x0 - m) & (pts[..., 0] <= x1 + m) & (pts[..., 1] >= y0 - m) & (pts[..., 1] <= y1 + m)
    plane = _fit_table(pts, valid, table_z_m)
    height = pts[..., 2] - (plane[0] * pts[..., 0] + plane[1] * pts[..., 1] + plane[2])
    img = np.asarray(rgb_img, dtype=float) / 255.0
    table_px = valid & (np.abs(height) < 0.003)
    table_rgb = np.median(img[table_px], axis=0) if table_px.sum() > 10 else np.asarray(TABLE_RGB)
    gain = np.asarray(TABLE_RGB) / np.maximum(table_rgb, 1e-3)
    pal = palette(colors)
    mask = (valid & (height > cfg.min_height_m)).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    bricks = []
    for lab in range(1, n):
        if stats[lab, cv2.CC_STAT_AREA] < cfg.min_pixels:
            continue
        comp = labels == lab
        hs = height[comp]
        top = float(np.quantile(hs, 0.95))
        band = comp & (height >= top - cfg.band_m)
        xy = pts[band][:, :2]
        if len(xy) < 5:
            continue
        # pixel-centre points span the face less half a pixel on each side: grow by the pixel's footprint
        px_m = float(np.median(np.asarray(depth_m)[band])) / camera.intrinsics()[0, 0] * \
            (camera.width / np.asarray(depth_m).shape[1])
        (cx, cy), (w, h), ang = cv2.minAreaRect(xy.astype(np.float32) * 1000.0)
        w, h = (w / 1000.0 + px_m, h / 1000.0 + px_m)
        if w >= h:
            long_m, short_m, yaw = w, h, math.radians(ang)
        else:
            long_m, short_m, yaw = h, w, math.radians(ang + 90.0)
        upright = cfg.upright_top_m[0] <= top <= cfg.upright_top_m[1]
        btype = _type_of(long_m, short_m, cfg.size_tol_m) if upright else None
        period = math.pi / 2 if btype is not None and BRICK_TYPES[btype].length == BRICK_TYPES[btype].width \
            else math.pi
        yaw = (yaw + period / 2) % period - period / 2
        centre = np.array([cx, cy]) / 1000.0  # the rectangle's centre: unbiased by perspective sampling density
        half_h = BRICK_TYPES[btype].height_m / 2 if btype else top / 2
        z = plane[0] * centre[0] + plane[1] * centre[1] + plane[2] + half_h
        observed = np.median(img[band], axis=0)
        albedo = np.clip(observed * gain, 0.0, 1.5)
        x, y, bw, bh = stats[lab, :4]
        truncated = bool(x == 0 or y == 0 or x + bw >= mask.shape[1] or y + bh >= mask.shape[0])
        color = classify_color(observed, 1.0 / gain, pal)
        bricks.append(BrickDetection(btype, color, np.array([centre[0], centre[1], z]), yaw,
                                     (long_m, short_m), top, upright, int(comp.sum()), comp,
                                     pts[comp][:, :2].copy(), tuple(float(v) for v in albedo), truncated))
    return Detections(bricks, table_rgb, plane, time.perf_counter() - t0, height, pts)
