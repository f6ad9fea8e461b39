"""Randomized workspace scenes with ground-truth labels, for training and testing the perception stages.

Scenes are built in the simulated world itself (:class:`brickcraft.sim.world.World`: table, studded
baseplate, Panda arm, brick shapes and colours), without running physics: a partial paper design at a random
placement, the hand hovering near the next brick's place, often holding it, sometimes a brick waiting at the
feeder and distractor objects, a jittered workspace camera and randomized light (and, for robustness,
sometimes recoloured table and baseplate). Labels come from the segmentation buffer: 1 structure (bricks on
the baseplate), 2 gripper (the robot body: hand, fingers and any arm link in view), 3 the held brick.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from brickcraft.bricks.model import Brick, Structure
from brickcraft.sim.camera import CameraModel, Lighting, nominal_workspace_camera
from brickcraft.sim.geometry import brick_pose_m, structure_center_m, yaw_quat_xyzw

#: The paper's four long-horizon structures (2x2 Duplo, one row), in a bottom-up build order.
PAPER_DESIGNS: dict[str, tuple[tuple[int, int, int], ...]] = {
    "pyramid": ((0, 0, 0), (2, 0, 0), (4, 0, 0), (1, 0, 1), (3, 0, 1), (2, 0, 2)),
    "stairs": ((0, 0, 0), (2, 0, 0), (4, 0, 0), (6, 0, 0), (0, 0, 1), (2, 0, 1), (4, 0, 1), (0, 0, 2), (2, 0, 2),
               (0, 0, 3)),
    "house": ((0, 0, 0), (2, 0, 0), (4, 0, 0), (0, 0, 1), (4, 0, 1), (0, 0, 2), (4, 0, 2), (1, 0, 3), (3, 0, 3),
              (2, 0, 4)),
    "castle": ((0, 0, 0), (2, 0, 0), (4, 0, 0), (6, 0, 0), (0, 0, 1), (3, 0, 1), (6, 0, 1), (1, 0, 2), (3, 0, 2),
               (5, 0, 2), (3, 0, 3)),
}

LABEL_STRUCTURE, LABEL_GRIPPER, LABEL_TARGET = 1, 2, 3


def design_structure(name: str, n: int | None = None, color: str = "yellow") -> Structure:
    """The first ``n`` bricks (all when None) of one of :data:`PAPER_DESIGNS` as a Structure."""
    cells = PAPER_DESIGNS[name][: n if n is not None else None]
    return Structure(tuple(Brick.make(f"b{i}", "duplo_2x2", c, 0, color) for i, c in enumerate(cells)), name=name)


@dataclass
class SceneConfig:
    """Randomization ranges of a scene.

    Attributes:
        width, height: image size.
        colors: brick colour names drawn from (names of ``brickcraft.sim.world.COLORS``).
        single_color_prob: probability that all bricks of a scene share one colour.
        offset_x, offset_y: inclusive ranges of the structure's placement on the baseplate (studs).
        cam_pos_mm, cam_ang_deg: workspace camera jitter.
        robot_prob: probability that the hand is near the structure (else the arm stays at home).
        held_prob: probability that it holds the next brick (given it is near).
        feeder_prob: probability of a loose brick waiting at the feeder (background).
        distractor_prob: probability of one distractor object on the table (background).
        recolor_prob: probability of a random table and baseplate colour (robustness; else the world's).
        light_jitter: randomize the light.
        visual_detail: the world's robot / baseplate visual meshes (``full`` or ``low``; the committed U-Net
            was trained on ``full``). Ignored by a world without that setting.
        robot: the world's robot model name (default: the world's default).
    """

    width: int = 96
    height: int = 96
    colors: tuple[str, ...] = ("yellow", "red", "blue", "green", "orange", "white", "lime", "purple")
    single_color_prob: float = 0.5
    offset_x: tuple[int, int] = (3, 9)
    offset_y: tuple[int, int] = (9, 13)
    cam_pos_mm: float = 5.0
    cam_ang_deg: float = 2.0
    robot_prob: float = 0.85
    held_prob: float = 0.75
    feeder_prob: float = 0.5
    distractor_prob: float = 0.3
    recolor_prob: float = 0.25
    light_jitter: bool = True
    visual_detail: str = "full"
    robot: str = ""


@dataclass
class Scene:
    """One rendered randomized scene.

    Attributes:
        rgb: uint8[H,W,3].
        labels: int64[H,W] (0 background, 1 structure, 2 gripper, 3 target).
        seg: int32[H,W] raw segmentation buffer (body uids).
        camera: the (jittered) camera.
        structure: the bricks on the baseplate (design coordinates).
        offset_studs: their placement.
        body_of: brick id -> body uid (structure bricks).
        robot_body: the robot's body uid.
        target: the held brick (None if nothing is held) and its body uid.
        depth_m: the view's depth (metres), as the camera gives it.
    """

    rgb: np.ndarray
    labels: np.ndarray
    seg: np.ndarray
    camera: CameraModel
    structure: Structure
    offset_studs: tuple[int, int]
    body_of: dict[str, int] = field(default_factory=dict)
    robot_body: int = -1
    target: Brick | None = None
    target_body: int = -1
    #: float32[H,W] the view's depth (metres along the view axis), as the world's RGB-D camera gives it
    depth_m: np.ndarray | None = None


def random_lighting(rng: np.random.Generator) -> Lighting:
    """A randomized light around the world's default (direction, ambient / diffuse / specular)."""
    d = (rng.uniform(-0.8, 0.8), rng.uniform(-1.0, 0.0), rng.uniform(0.7, 1.5))
    return Lighting(direction=d, ambient=float(rng.uniform(0.45, 0.75)), diffuse=float(rng.uniform(0.3, 0.6)),
                    specular=float(rng.uniform(0.0, 0.12)))


def random_structure(rng: np.random.Generator, cfg: SceneConfig) -> tuple[Structure, Brick]:
    """A random partial paper design and its next brick (the one the robot would add)."""
    name = str(rng.choice(list(PAPER_DESIGNS)))
    cells = PAPER_DESIGNS[name]
    n = int(rng.integers(1, len(cells)))  # at least one brick placed, at least one left to add
    if rng.random() < cfg.single_color_prob:
        colors = [str(rng.choice(cfg.colors))] * len(cells)
    else:
        colors = [str(rng.choice(cfg.colors)) for _ in cells]
    bricks = [Brick.make(f"b{i}", "duplo_2x2", c, 0, colors[i]) for i, c in enumerate(cells)]
    return Structure(tuple(bricks[:n]), name=name), bricks[n]


def make_world(size: int = 96, visual_detail: str = "full", robot: str = ""):
    """A simulated world with a ``size``-px workspace camera and the given visual detail / robot."""
    from brickcraft.sim.world import World, WorldConfig

    kw: dict = {"workspace_size": int(size)}
    if "visual_detail" in {f.name for f in dataclasses.fields(WorldConfig)}:
        kw["visual_detail"] = visual_detail
    if robot:
        kw["robot"] = robot
    return World(WorldConfig(**kw))


class SceneGenerator:
    """Builds randomized scenes in one reused simulated world (call :meth:`close`)."""

    def __init__(self, cfg: SceneConfig | None = None) -> None:
        from brickcraft.sim.world import PLATE_RGBA, TABLE_RGBA

        self.cfg = cfg or SceneConfig()
        if self.cfg.width != self.cfg.height:
            raise ValueError("SceneConfig: the world's workspace camera is square; width must equal height")
        self.world = make_world(self.cfg.width, self.cfg.visual_detail, self.cfg.robot)
        self._default_rgba = (TABLE_RGBA, PLATE_RGBA)
        self._n = 0

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> "SceneGenerator":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _reset(self) -> None:
        w = self.world
        w.release_grasp()
        for bid in list(w.bodies):
            w.remove_brick(bid)
        for d in w.distractors:
            w.p.removeBody(d, physicsClientId=w.cid)
        w.distractors.clear()

    def sample(self, rng: np.random.Generator, structure: Structure | None = None, target: Brick | None = None,
               offset_studs: tuple[int, int] | None = None, camera: CameraModel | None = None,
               hand: str | None = None, target_pose_m=None) -> Scene:
        """Render one scene; any argument given overrides its random draw.

        Args:
            rng: random source.
            structure, target: the bricks on the plate and the next one (random partial design if None).
            offset_studs: placement on the baseplate.
            camera: the camera (nominal camera jittered if None).
            hand: ``"held"``, ``"empty"`` (hand near, nothing held) or ``"away"`` (arm at home); random if None.
            target_pose_m: with ``hand="held"``, put the held brick here (centre, quat) instead of in the hand.
        """
        cfg, w = self.cfg, self.world
        p = w.p
        self._reset()
        self._n += 1
        if structure is None:
            structure, target = random_structure(rng, cfg)
        if offset_studs is None:
            offset_studs = (int(rng.integers(cfg.offset_x[0], cfg.offset_x[1] + 1)),
                            int(rng.integers(cfg.offset_y[0], cfg.offset_y[1] + 1)))
        if camera is None:
            camera = nominal_workspace_camera(cfg.width, cfg.height).jittered(rng, cfg.cam_pos_mm, cfg.cam_ang_deg)
        if hand is None:
            hand = "away" if rng.random() > cfg.robot_prob else ("held" if rng.random() < cfg.held_prob else "empty")
        w.offset = tuple(offset_studs)
        w.camera = camera
        w.lighting = random_lighting(rng) if cfg.light_jitter else Lighting()
        if rng.random() < cfg.recolor_prob:
            t_rgba = (*rng.uniform(0.2, 0.9, 3), 1.0)
            p_rgba = (*rng.uniform(0.1, 0.8, 3), 1.0)
        else:
            t_rgba, p_rgba = self._default_rgba
        p.changeVisualShape(w.table, -1, rgbaColor=list(t_rgba), physicsClientId=w.cid)
        p.changeVisualShape(w.plate, -1, rgbaColor=list(p_rgba), physicsClientId=w.cid)
        body_of = {}
        for b in structure:  # free bodies at their grid poses: no physics runs, so nothing needs locking
            pos, quat = brick_pose_m(b, offset_studs)
            body_of[b.id] = w.add_brick(b, locked=False, pos_m=pos, quat_xyzw=quat)
        if rng.random() < cfg.feeder_prob:
            w.spawn_at_feeder(Brick.make("feeder", "duplo_2x2", (0, 0, 0), 0, str(rng.choice(cfg.colors))),
                              dpos_m=tuple(rng.uniform(-0.03, 0.03, 2)), dyaw_rad=float(rng.uniform(-0.5, 0.5)))
        if rng.random() < cfg.distractor_prob:
            c = structure_center_m(structure, offset_studs)
            side = float(rng.choice([-1.0, 1.0]))
            pos = c + np.array([side * rng.uniform(0.12, 0.2), rng.uniform(0.02, 0.12), 0.0])
            size = float(rng.uniform(0.015, 0.04))
            pos[2] = size / 2
            w.add_distractor(str(rng.choice(["box", "cylinder", "sphere"])), pos, size,
                             (*rng.uniform(0.1, 0.95, 3), 1.0))
        held, tgt_body = None, -1
        if hand == "away":
            w.robot.reset()
        else:
            tb = target or Brick.make("tgt", "duplo_2x2", (0, 0, 0))
            goal = brick_pose_m(tb, offset_studs)[0] if target is not None else structure_center_m(structure,
                                                                                                   offset_studs)
            yaw = float(rng.choice([0.0, math.pi / 2])) + float(rng.normal(0, 0.05))
            ee = goal + np.array([rng.normal(0, 0.03), rng.normal(0, 0.012), rng.uniform(0.0, 0.10)])
            width = tb.type.width * tb.type.pitch_m
            opening = width if hand == "held" else float(rng.uniform(width + 0.005, w.robot.spec.max_opening_m))
            w.teleport_ee(ee, yaw, gripper=1.0 - opening / w.robot.spec.max_opening_m, iters=3)
            if hand == "held":
                held = Brick(tb.id, tb.type, (0, 0, 0), 0, tb.color)
                if target_pose_m is not None:
                    pos, quat = target_pose_m
                else:
                    pos, _ = w.robot.ee_pose()
                    quat = yaw_quat_xyzw(w.robot.ee_yaw())
                tgt_body = w.add_brick(held, locked=False, pos_m=pos, quat_xyzw=quat)
        frame = w.render("workspace")
        seg = frame.seg
        labels = np.zeros(seg.shape, dtype=np.int64)
        labels[np.isin(seg, list(body_of.values()))] = LABEL_STRUCTURE
        labels[seg == w.robot.body] = LABEL_GRIPPER
        if tgt_body >= 0:
            labels[seg == tgt_body] = LABEL_TARGET
        return Scene(rgb=frame.rgb, labels=labels, seg=seg, camera=camera, structure=structure,
                     offset_studs=tuple(offset_studs), body_of=body_of, robot_body=w.robot.body, target=held,
                     target_body=tgt_body, depth_m=frame.depth_m)


def generate_dataset(n: int, seed: int, cfg: SceneConfig | None = None) -> tuple[np.ndarray, np.ndarray]:
    """``n`` scenes: (rgb uint8[N,H,W,3], labels uint8[N,H,W]); same seed, same data."""
    rng = np.random.default_rng(seed)
    with SceneGenerator(cfg) as gen:
        scenes = [gen.sample(rng) for _ in range(n)]
    return (np.stack([s.rgb for s in scenes]), np.stack([s.labels.astype(np.uint8) for s in scenes]))
