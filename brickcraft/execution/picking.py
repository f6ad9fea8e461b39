"""The pick phase of a plan step: from the feeder (the pose pick) or from the pick area (by pixels or the oracle).

Three ways, chosen by the run's config (``ExecConfig.pick`` and whether the world has a pick area):

* **feeder** (no pick area): the plan's brick lies at the feeder and the pose pick takes it (privileged).
* **pick area, ``pick=pixels``** (:class:`~brickcraft.skills.pixel_pick.PixelPickConfig`): the pixel pick finds a
  brick of the step's type and colour among the scattered ones from the cameras only, through a
  :class:`WorldArm` (waypoints out, observations in; no segmentation buffer). Not privileged.
* **pick area, ``pick=oracle``** (:class:`~brickcraft.skills.oracle_pick.OraclePickConfig`): the same skill with
  the simulator's poses in place of its localization (privileged: the upper bound of the pick).

In the pick area the bricks are anonymous (``pick_00``, ...). Once a matching brick is held, the execution gives
its body the plan brick's identity (:meth:`World.rename_brick`), so ground truth judges the placement as before;
a grasped brick of the wrong type or colour is put down and the attempt fails as ``perception``. A brick left by
a failed attempt (misplaced on the structure, dropped) is taken away before the next attempt -- the operator
clears it, a simulator operation recorded in the step's detail -- and the retry takes a fresh brick from the area.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from brickcraft.execution.context import observe
from brickcraft.sim.interface import Observation
from brickcraft.sim.privileged import PrivilegeLog
from brickcraft.sim.trajectory import Waypoint, run_waypoints
from brickcraft.skills.oracle_pick import OraclePick, OraclePickConfig
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.pixel_pick import PixelPick, PixelPickConfig


class WorldArm:
    """The arm as the pixel pick sees it: ``move(waypoints)`` drives it, ``observe(views)`` renders the named views
    with proprioception (never the segmentation buffer)."""

    def __init__(self, world: Any) -> None:
        self._world = world

    def move(self, waypoints: list[Waypoint]) -> int:
        return run_waypoints(self._world, waypoints)

    def observe(self, views: tuple[str, ...]) -> Observation:
        return observe(self._world, views, seg=False)


@dataclass
class PickRecord:
    """One pick attempt's outcome, for the metrics: mode, success, failure class, the detections' compute times
    (s) and, for the pixel pick, the estimate's error against the grasped body (judged after the fact)."""

    mode: str
    ok: bool
    failure: str | None
    reason: str
    localize_s: list[float] = field(default_factory=list)
    grasps: int = 0


def pick_mode(world: Any, cfg: PickConfig) -> str:
    """``feeder`` (the pose pick), ``pixels`` or ``oracle`` (see the module docstring); raises ValueError naming the
    fix when the pick and the scene do not go together."""
    area = getattr(world, "pick_area", None) is not None
    mode = "oracle" if isinstance(cfg, OraclePickConfig) else "pixels" if isinstance(cfg, PixelPickConfig) \
        else "feeder"
    if area and mode == "feeder":
        raise ValueError("pick=pose takes the brick from the feeder, but this run lays the bricks out in a pick area "
                         "(sim.pick_area): use pick=pixels or pick=oracle, or sim.pick_area=none")
    if not area and mode != "feeder":
        raise ValueError(f"pick={mode} takes the bricks from a pick area, but this run has none: set "
                         f"sim.pick_area=scatter (or a layout file), or use pick=pose")
    return mode


def clear_leftover(world: Any, tgt: Any) -> str | None:
    """Take away the body carrying the plan brick's id from a failed attempt (pick-area runs); returns a note."""
    if tgt.id not in world.bodies:
        return None
    world.remove_brick(tgt.id)
    return f"cleared the {tgt.id} of the failed attempt"


def grasp_across(tgt: Any, grasp_axis: str | None) -> str | None:
    """``length`` when the plan closes the fingers along a 2x4's long side at its designed rot, else None."""
    bt = tgt.type
    if bt.length == bt.width or grasp_axis is None:
        return None
    width_axis = "y" if tgt.rot % 2 == 0 else "x"  # a 2x4's width lies along y at rot 0
    return None if grasp_axis == width_axis else "length"


def pick_from_area(world: Any, tgt: Any, cfg: PixelPickConfig, calib: Any, log: PrivilegeLog,
                   grasp_axis: str | None = None) -> tuple[int, str | None, str, PickRecord]:
    """One pick attempt from the pick area (``grasp_axis``: the plan step's closing axis); returns (cycles,
    failure detail or None, failure class, record)."""
    mode = pick_mode(world, cfg)
    skill = OraclePick(cfg, calib, log.handle("pick.oracle")) if mode == "oracle" else PixelPick(cfg, calib)
    out = skill.run(WorldArm(world), tgt.type.name, tgt.color, grasp_across(tgt, grasp_axis))
    rec = PickRecord(mode, out.ok, out.failure, out.reason, list(out.localize_s), out.grasps)
    if not out.ok:
        if world.held is not None:
            world.release_grasp("pick failed")
        return out.cycles, f"pick: {out.reason}", out.failure or "grasp", rec
    got = world.brick_of[world.held]
    if got.type.name != tgt.type.name or got.color != tgt.color:  # ground truth judges the identification
        world.release_grasp("wrong brick")
        why = f"pick: took a {got.color} {got.type.name} for the {tgt.color} {tgt.type.name} {tgt.id}"
        rec.ok, rec.failure, rec.reason = False, "perception", why
        return out.cycles, why, "perception", rec
    world.rename_brick(got.id, tgt)
    return out.cycles, None, "", rec
