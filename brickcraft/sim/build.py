"""A live world built from a seeded trial: the one door from the trial's plain data to a running simulator.

Kept apart from :mod:`brickcraft.sim.trial` (plain data) so that reading a trial or its config never imports the
live world; whoever builds worlds (the execution job runner, tests) imports this module.
"""

from __future__ import annotations

from dataclasses import replace

from brickcraft.sim.config import WorldConfig
from brickcraft.sim.trial import Trial
from brickcraft.sim.world import World


def build_world(trial: Trial, world_cfg: WorldConfig | None = None) -> World:
    """A fresh world configured by a trial (placement offset, camera, light, distractors, feeder)."""
    wc = world_cfg or WorldConfig()
    fx, fy = wc.feeder_pos_m
    wc = replace(wc, offset_studs=tuple(trial.offset_studs),
                 feeder_pos_m=(fx + trial.feeder_dpos_m[0], fy + trial.feeder_dpos_m[1]),
                 feeder_yaw_rad=wc.feeder_yaw_rad + trial.feeder_dyaw_rad)
    world = World(wc)
    world.camera = trial.camera.resized(wc.workspace_size, wc.workspace_size)
    world.lighting = trial.lighting
    for d in trial.distractors:
        world.add_distractor(d.kind, d.pos_m, d.size_m, d.rgba)
    return world
