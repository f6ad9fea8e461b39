"""Low-poly rendering meshes for the robot: decimated copies of the Panda's visual OBJs, cached on disk.

PyBullet's TinyRenderer transforms and rasterizes every triangle of every visual shape each frame; the stock
Panda visual meshes hold ~110k triangles, about three quarters of a 96-px frame's cost. Each material group of a
link mesh (white shell, dark joint rings, ...) is decimated on its own (quadric decimation with the
``fast_simplification`` package when installed, else vertex clustering), so the colours and the silhouette stay
those of the stock arm. The result is one OBJ per colour in the mesh cache (written atomically); the URDF gives
each its own ``<visual>`` with that colour. Collision meshes are never touched.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from brickcraft.atomic import atomic_write_text
LOWPOLY_VERSION = "3"
#: Keep about this fraction of each material group's triangles, at least ``MIN_FACES`` (smaller groups whole).
KEEP_FRACTION = 0.08
MIN_FACES = 400


def _method() -> str:
    """``quadric`` (fast_simplification installed) or ``cluster``: part of the cache key (different meshes)."""
    try:
        import fast_simplification  # noqa: F401

        return "quadric"
    except ImportError:
        return "cluster"


def _decimate(vertices: np.ndarray, faces: np.ndarray, keep: float) -> tuple[np.ndarray, np.ndarray]:
    """(vertices float[V,3], faces int[F,3]) with about ``keep`` of the faces."""
    if len(faces) < MIN_FACES:
        return vertices, faces
    try:
        import fast_simplification

        keep = max(keep, MIN_FACES / len(faces))
        v, f = fast_simplification.simplify(vertices.astype(np.float32), faces.astype(np.int32),
                                            target_reduction=1.0 - keep)
        return np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)
    except ImportError:
        return _cluster(vertices, faces, max(keep, MIN_FACES / len(faces)))


def _cluster(vertices: np.ndarray, faces: np.ndarray, keep: float) -> tuple[np.ndarray, np.ndarray]:
    """Vertex-clustering decimation: snap vertices to a grid sized for ~``keep`` of the faces, drop degenerates."""
    extent = float(np.ptp(vertices, axis=0).max()) or 1.0
    cells = max(4, int(np.sqrt(len(faces) * keep / 2.0)))
    key = np.floor((vertices - vertices.min(axis=0)) / (extent / cells)).astype(np.int64)
    _, inv = np.unique(key, axis=0, return_inverse=True)
    inv = inv.reshape(-1)
    sums = np.zeros((inv.max() + 1, 3))
    np.add.at(sums, inv, vertices)
    counts = np.bincount(inv).astype(float)[:, None]
    f = inv[faces]
    good = (f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 0] != f[:, 2])
    return sums / counts, f[good]


def _groups(path: str):
    """[(name, rgba float[4], vertices, faces)] of an OBJ's material groups."""
    import trimesh

    scene = trimesh.load(path, force="scene", process=False)
    out = []
    for name, g in scene.geometry.items():
        mat = getattr(g.visual, "material", None)
        rgba = getattr(mat, "diffuse", None)
        if rgba is None:
            rgba = getattr(mat, "main_color", None)
        rgba = np.asarray(rgba if rgba is not None else (230, 230, 230, 255), dtype=float) / 255.0
        # geometry of a scene node may carry a transform (none in the Panda OBJs); apply it when present
        verts = np.asarray(g.vertices, dtype=float)
        try:
            tf = scene.graph.get(name)[0] if name in scene.graph.nodes else np.eye(4)
        except Exception:
            tf = np.eye(4)
        verts = verts @ np.asarray(tf)[:3, :3].T + np.asarray(tf)[:3, 3]
        out.append((name, rgba, verts, np.asarray(g.faces, dtype=np.int64)))
    return out


def _write_obj(path: Path, vertices: np.ndarray, faces: np.ndarray) -> None:
    """Write one triangle mesh as an OBJ file, atomically."""
    lines = [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in vertices]
    lines += [f"f {a + 1} {b + 1} {c + 1}" for a, b, c in faces]
    atomic_write_text(path, "\n".join(lines) + "\n")


def lowpoly_meshes(src: str, keep: float = KEEP_FRACTION) -> list[tuple[str, tuple[float, float, float, float]]]:
    """Decimated copies of the OBJ ``src``, one per colour: [(obj path, rgba)], created once in the mesh cache.

    The stock meshes colour their parts through a texture palette; a URDF link gets one ``<visual>`` per colour
    instead (see :func:`brickcraft.sim.robot.long_finger_urdf`).
    """
    import trimesh

    from brickcraft.sim.meshes import cache_dir

    tag = hashlib.sha1(f"{LOWPOLY_VERSION}{os.path.abspath(src)}{keep}{_method()}".encode()).hexdigest()[:10]
    by_color: dict[tuple, list] = {}
    for _, rgba, v, f in _groups(src):
        by_color.setdefault(tuple(round(float(c), 3) for c in rgba), []).append((v, f))
    out = []
    for k, (rgba, parts) in enumerate(sorted(by_color.items())):
        path = cache_dir() / f"lowpoly_{Path(src).stem}_{tag}_{k}.obj"
        if not path.exists():
            mesh = trimesh.util.concatenate([trimesh.Trimesh(v, f, process=False) for v, f in parts])
            mesh.merge_vertices(merge_tex=True, merge_norm=True)  # UV seams split vertices; decimation needs them joined
            v, f = _decimate(np.asarray(mesh.vertices), np.asarray(mesh.faces), keep)
            _write_obj(path, v, f)
        out.append((str(path), rgba))
    return out


def triangle_count(path: str) -> int:
    """Number of triangles in an OBJ (all groups)."""
    return sum(len(f) for *_, f in _groups(path))
