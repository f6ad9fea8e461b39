"""Brick and baseplate meshes (trimesh), cached on disk, and their PyBullet shapes.

Rendering mesh: the body box plus cylindrical studs, centred on the body box centre (studs on top).
Collision: the body box shrunk by :data:`COLLISION_INSET_M` on each side (real Duplo has play between
neighbours) plus one square box per stud (the baseplate: its triangle mesh, studs as cylinders); the hollow underside is not modelled — engagement is the
interlock model's job (it snaps the brick down over the studs and disables the overlapping pair's collisions).
"""

from __future__ import annotations

import hashlib
import os
import tempfile
from pathlib import Path

import numpy as np

from brickcraft.atomic import atomic_save
from brickcraft.bricks.library import BrickType
from brickcraft.sim.geometry import PLATE_STUDS, PLATE_THICKNESS_M, STUD_DIAMETER_M, STUD_HEIGHT_M

COLLISION_INSET_M = 0.0004
#: Side of a stud's square collision box (the cylinder's area: sqrt(pi)/2 x diameter).
STUD_COLLISION_SIDE_M = STUD_DIAMETER_M * 0.886
MESH_VERSION = "2"


def cache_dir() -> Path:
    """Mesh cache folder: ``$BRICKCRAFT_CACHE/meshes`` or the system temp folder."""
    root = os.environ.get("BRICKCRAFT_CACHE") or os.path.join(tempfile.gettempdir(), "brickcraft_cache")
    d = Path(root) / "meshes"
    d.mkdir(parents=True, exist_ok=True)
    return d


def _open_stud(radius: float, height: float, sections: int):
    """A stud without its (never visible) bottom cap: side quads + top fan, centred like trimesh's cylinder."""
    import trimesh

    a = np.linspace(0.0, 2 * np.pi, sections, endpoint=False)
    ring = np.stack([radius * np.cos(a), radius * np.sin(a)], axis=1)
    v = np.concatenate([np.c_[ring, np.full(sections, -height / 2)], np.c_[ring, np.full(sections, height / 2)],
                        [[0.0, 0.0, height / 2]]])
    faces = []
    for k in range(sections):
        n = (k + 1) % sections
        faces += [[k, n, sections + n], [k, sections + n, sections + k], [2 * sections, sections + k, sections + n]]
    return trimesh.Trimesh(v, np.asarray(faces), process=False)


def _studded_box(size_m, studs_xy: tuple[int, int], pitch_m: float, sections: int, open_studs: bool = False):
    import trimesh

    sx, sy, sz = size_m
    parts = [trimesh.creation.box(extents=(sx, sy, sz))]
    nx, ny = studs_xy
    for i in range(nx):
        for j in range(ny):
            c = (_open_stud(STUD_DIAMETER_M / 2.0, STUD_HEIGHT_M, sections) if open_studs else
                 trimesh.creation.cylinder(radius=STUD_DIAMETER_M / 2.0, height=STUD_HEIGHT_M, sections=sections))
            c.apply_translation(((i + 0.5) * pitch_m - sx / 2.0, (j + 0.5) * pitch_m - sy / 2.0,
                                 sz / 2.0 + STUD_HEIGHT_M / 2.0))
            parts.append(c)
    return trimesh.util.concatenate(parts)


def _cached(name: str, build) -> str:
    path = cache_dir() / name
    if not path.exists():
        mesh = build()
        atomic_save(path, lambda tmp: mesh.export(tmp, file_type="obj"))
    return str(path)


def brick_mesh_path(bt: BrickType) -> str:
    """OBJ file of a brick's rendering mesh (created once, atomically)."""
    key = hashlib.sha1(f"{MESH_VERSION}{bt.length}{bt.width}{bt.pitch_m}{bt.height_m}".encode()).hexdigest()[:10]
    return _cached(f"brick_{bt.length}x{bt.width}_{key}.obj",
                   lambda: _studded_box(bt.size_m, (bt.length, bt.width), bt.pitch_m, 16))


def plate_mesh_path(pitch_m: float, studs=PLATE_STUDS) -> str:
    """OBJ file of the baseplate's rendering mesh."""
    size = (studs[0] * pitch_m, studs[1] * pitch_m, PLATE_THICKNESS_M)
    return _cached(f"plate_{studs[0]}x{studs[1]}_{MESH_VERSION}.obj",
                   lambda: _studded_box(size, studs, pitch_m, 6))


def plate_visual_mesh_path(pitch_m: float, studs=PLATE_STUDS) -> str:
    """OBJ file of the baseplate's light rendering mesh: the same studs without their hidden bottom caps."""
    size = (studs[0] * pitch_m, studs[1] * pitch_m, PLATE_THICKNESS_M)
    return _cached(f"plate_{studs[0]}x{studs[1]}_{MESH_VERSION}_open.obj",
                   lambda: _studded_box(size, studs, pitch_m, 6, open_studs=True))


def stud_centres_m(studs_xy: tuple[int, int], pitch_m: float, size_m) -> np.ndarray:
    """Stud centres float[N,3] in the body frame (body box centred at the origin)."""
    sx, sy, sz = size_m
    return np.array([((i + 0.5) * pitch_m - sx / 2.0, (j + 0.5) * pitch_m - sy / 2.0, sz / 2.0 + STUD_HEIGHT_M / 2.0)
                     for i in range(studs_xy[0]) for j in range(studs_xy[1])])


def create_brick_shapes(client: int, bt: BrickType, rgba) -> tuple[int, int]:
    """(collision shape id, visual shape id) of a brick type in one client."""
    import pybullet as p

    sx, sy, sz = bt.size_m
    half = [sx / 2 - COLLISION_INSET_M, sy / 2 - COLLISION_INSET_M, sz / 2]
    centres = stud_centres_m((bt.length, bt.width), bt.pitch_m, bt.size_m)
    n = len(centres)
    # studs collide as boxes: Bullet's box-box contact is stable, cylinder caps resting on boxes are not
    sh = STUD_COLLISION_SIDE_M / 2.0
    col = p.createCollisionShapeArray(
        shapeTypes=[p.GEOM_BOX] * (n + 1),
        halfExtents=[half] + [[sh, sh, STUD_HEIGHT_M / 2.0]] * n,
        collisionFramePositions=[[0, 0, 0]] + [list(c) for c in centres],
        physicsClientId=client)
    vis = p.createVisualShape(p.GEOM_MESH, fileName=brick_mesh_path(bt), rgbaColor=list(rgba),
                              specularColor=[0.2, 0.2, 0.2], physicsClientId=client)
    return col, vis


def create_plate_shapes(client: int, pitch_m: float, rgba, studs=PLATE_STUDS,
                        light_visual: bool = False) -> tuple[int, int]:
    """(collision, visual) shapes of the baseplate (a static body), centred on its plate box centre; with
    ``light_visual`` the visual is :func:`plate_visual_mesh_path` (collision unchanged)."""
    import pybullet as p

    # PyBullet compounds hold at most 16 children: the plate collides as a static concave triangle mesh.
    col = p.createCollisionShape(p.GEOM_MESH, fileName=plate_mesh_path(pitch_m, studs),
                                 flags=p.GEOM_FORCE_CONCAVE_TRIMESH, physicsClientId=client)
    vis_path = plate_visual_mesh_path(pitch_m, studs) if light_visual else plate_mesh_path(pitch_m, studs)
    vis = p.createVisualShape(p.GEOM_MESH, fileName=vis_path, rgbaColor=list(rgba),
                              physicsClientId=client)
    return col, vis
