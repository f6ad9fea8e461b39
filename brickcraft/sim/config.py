"""What a simulated world is built from: :class:`WorldConfig` (picklable, so any process can rebuild a world)."""

from __future__ import annotations

from dataclasses import dataclass, field

from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS
from brickcraft.sim.interlock import InterlockConfig


@dataclass
class WorldConfig:
    """Everything a world is built from (picklable)."""

    robot: str = "panda_long"
    time_step_s: float = 1.0 / 240.0
    control_hz: float = 10.0
    workspace_size: int = 96
    wrist_size: int = 96
    wrist_fov_deg: float = 70.0
    #: the ``workspace_hi`` view: the workspace camera at this many times its resolution (the zoom view's source)
    hi_factor: int = 3
    renderer: str = "tiny"
    #: ``low``: decimated robot visual meshes and a lighter baseplate visual mesh (see docs/sim.md, Speed);
    #: ``full``: the stock Panda visual meshes and the plate's collision mesh as its visual. Physics is identical.
    visual_detail: str = "low"
    solver_iterations: int = 60
    grasp_force_n: float = 40.0
    hold_stiffness_n_per_m: float = 5000.0
    #: guarded moves (``Action.max_push_n``): back-off per newton above the limit and at most per IK update
    push_backoff_m_per_n: float = 2e-5
    push_backoff_max_m: float = 2e-4
    slip_m: float = 0.006
    slip_deg: float = 8.0
    feeder_pos_m: tuple[float, float] = (0.42, 0.26)
    feeder_yaw_rad: float = 0.0
    offset_studs: tuple[int, int] = NOMINAL_OFFSET_STUDS
    interlock: InterlockConfig = field(default_factory=InterlockConfig)

    @property
    def substeps(self) -> int:
        """Physics steps per control cycle."""
        return int(round(1.0 / (self.control_hz * self.time_step_s)))
