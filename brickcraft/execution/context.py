"""What the execution layer hands a skill: the step's context and each cycle's observation.

The loop hosts the live world; a policy, a controller rule and a perception stage get only what this module builds
from it under the observation contract (:mod:`brickcraft.sim.interface`): a :class:`StepContext` (the plan step's
symbols, fixed calibration, a lazy renderer of the expected state from the nominal camera) and an
:class:`Observation` per cycle.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Callable, Iterable

from brickcraft.perception.render import ReferenceRenderer, RenderConfig
from brickcraft.perception.types import VisualReference
from brickcraft.sim.camera import nominal_workspace_camera
from brickcraft.sim.geometry import PLATE_ORIGIN_M
from brickcraft.sim.interface import Calibration, Observation, StepContext

#: the table's top surface is the world's z = 0 (the baseplate lies on it)
TABLE_HEIGHT_M = 0.0


def calibration(world: Any) -> Calibration:
    """The fixed calibration of ``world``'s build: the nominal workspace camera, the baseplate, the table."""
    cfg = world.cfg
    cam = nominal_workspace_camera(cfg.workspace_size, cfg.workspace_size)
    spec = world.robot.spec
    area = getattr(world, "pick_area", None)  # issue #16: the nominal camera and bounds of a pick area
    return Calibration(cam, tuple(float(v) for v in PLATE_ORIGIN_M), TABLE_HEIGHT_M, float(cfg.control_hz),
                       pick_camera=area.nominal_camera if area is not None else None,
                       pick_area_m=area.config.bounds_m() if area is not None else None,
                       wrist_cam_offset_m=tuple(spec.wrist_cam_offset_m), wrist_fov_deg=float(cfg.wrist_fov_deg),
                       gripper_max_opening_m=float(spec.max_opening_m), gripper_pad_offset_m=float(spec.pad_offset_m))


def expected_renderer(step: Any) -> Callable[[int, int], VisualReference]:
    """A lazy renderer of ``step``'s expected state from the nominal camera (each size rendered once)."""
    cache: dict[tuple[int, int], VisualReference] = {}

    def render(width: int, height: int) -> VisualReference:
        key = (int(width), int(height))
        if key not in cache:
            with ReferenceRenderer(RenderConfig(width=key[0], height=key[1])) as r:
                cache[key] = r.render_plan_step(step, alternatives=())  # misplacements serve only verification
        return cache[key]

    return render


def step_context(world: Any, step: Any) -> StepContext:
    """The :class:`StepContext` of ``step`` in ``world``'s build."""
    return StepContext(step, calibration(world), expected_renderer(step))


def observe(world: Any, views: Iterable[str], seg: bool = True) -> Observation:
    """This cycle's observation: the requested views, proprioception and the arm's last command.

    ``seg=False`` drops each frame's PRIVILEGED segmentation buffer (body ids per pixel): what a loop without
    oracle parts hands its policy and perception.
    """
    obs = world.observe(tuple(views))
    obs.commanded = world.control.last_target  # the controller's own command, not a sensor reading
    if not seg:
        obs.frames = {k: dataclasses.replace(f, seg=None) for k, f in obs.frames.items()}
    return obs
