"""The ``policy=null`` control of issue #15: the learned policy's closed loop with the network replaced by a descent.

:class:`NullPolicy` runs exactly the loop of :class:`~brickcraft.skills.learned.LearnedPolicy` -- the same
:class:`~brickcraft.skills.controller.Controller` built from the same ``rules`` / ``signals`` config, the same
chunking (a chunk of ``horizon`` actions, the first ``action_horizon`` executed, then a new one), the same
``preempt`` / ``apply`` calls -- but the "network" that makes each chunk reads nothing but proprioception:

* before the release: keep the start's x/y and yaw, go down ``descend_mps`` (the demonstrations' descent speed)
  per second from the current end-effector height, gripper closed;
* after the controller's release (press timeout, release latch): the same, upwards, gripper open (a network
  trained on the demonstrations retreats after letting go).

Everything else -- slow zone, contact press, force guard, guarded move, press timeout, release latch, termination
-- is the controller rules' doing. It reads no image, no tau and no target pose, so on a protocol whose start
tells nothing about the target it must fail; if it succeeds, the start (or a rule) leaks the target.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.skills.approach import APPROACHES, CoarseApproachConfig
from brickcraft.skills.controller.policy import ControlledPolicy
from brickcraft.skills.controller import RuleContext, RulesConfig, SignalsConfig, build_controller, coerce_nested
from brickcraft.skills.learned import tool_yaw_rad
from brickcraft.skills.proprio import ProprioView
from brickcraft.skills.scripted import ScriptedConfig


@dataclass
class NullConfig:
    """Settings of the null control (``stages/policy/null.yaml``).

    Attributes:
        descend_mps: descent speed (m/s); default the scripted expert's approach speed to the studs
            (``ScriptedConfig.align_speed_mps``), what the demonstrations descend at.
        retreat: after the release, rise at the same speed (else hold the height).
        horizon: actions per chunk (the learned policy's prediction horizon).
        action_horizon: actions executed per chunk before the next one (the learned policy's default).
        signals: the contact readings the rules share (as ``policy.signals`` of the learned policy).
        rules: the controller rules (as ``policy.rules`` of the learned policy).
        approach: ``coarse``: behind the learned skill's coarse approach (:mod:`brickcraft.skills.approach`):
            straight down from the hover above the pixel estimate, the control of a ``coarse`` learned skill.
        coarse: the coarse approach's settings.
    """

    descend_mps: float = ScriptedConfig().align_speed_mps
    retreat: bool = True
    horizon: int = 16
    action_horizon: int = 8
    signals: SignalsConfig = field(default_factory=SignalsConfig)
    rules: RulesConfig = field(default_factory=RulesConfig)
    approach: str = "staging"
    coarse: CoarseApproachConfig = field(default_factory=CoarseApproachConfig)

    def __post_init__(self) -> None:
        coerce_nested(self)  # YAML / Hydra hand the nested groups over as plain mappings
        if isinstance(self.coarse, dict):
            self.coarse = CoarseApproachConfig(**self.coarse)
        if self.approach not in APPROACHES:
            raise ValueError(f"null policy: approach must be one of {APPROACHES}, got {self.approach!r}")
        if self.descend_mps <= 0:
            raise ValueError(f"null policy: descend_mps must be > 0, got {self.descend_mps}")
        if not 1 <= self.action_horizon <= self.horizon:
            raise ValueError(f"null policy: need 1 <= action_horizon <= horizon, got {self.action_horizon} / "
                             f"{self.horizon}")


class NullPolicy(ControlledPolicy):
    """Straight down from the start under the learned policy's controller (see the module docstring).

    Args:
        config: the control's settings.
        control_hz: control cycles per second (``reset`` takes it from the step's calibration).
    """

    views: tuple[str, ...] = ()
    #: under the observation contract: no privileged handle
    privileged: bool = False
    #: no privileged carry above the target: in a whole plan the execution layer takes the picked brick to a
    #: staging pose first (issue #15), as for the learned skill
    handover: str = "staging"
    handover_min_m: float = 0.0
    #: reads no situated manual, so no perception runs for it
    perception = None

    def __init__(self, config: NullConfig | None = None, control_hz: float = 10.0) -> None:
        super().__init__()
        self.cfg = config or NullConfig()
        self.control_hz = float(control_hz)
        self.controller = build_controller(self.cfg.rules, self.cfg.signals)
        self.start_xy_m = np.zeros(2)
        self.start_yaw_rad = 0.0
        self.chunks = 0

    # -- protocol (done, phase, cycles, aborted, rule_counts: ControlledPolicy) ------------------------------
    def reset(self, ctx: StepContext, obs: Observation) -> None:
        """Start at the observed end-effector x/y and the last commanded yaw (the start pose, whatever it is)."""
        self.control_hz = float(ctx.calibration.control_hz)
        yaw = obs.commanded[1] if obs.commanded is not None else tool_yaw_rad(obs.proprio.ee_quat)
        self.start_xy_m = np.asarray(obs.proprio.ee_pos_m, dtype=float)[:2].copy()
        self.start_yaw_rad = float(yaw)
        self.controller.reset(RuleContext(ctx.step), self.start_yaw_rad)
        self._clear_queue()

    def chunk(self, view: ProprioView) -> np.ndarray:
        """The "network" output float[horizon, 5] (x, y, z, yaw, gripper) from proprioception alone."""
        n = int(self.cfg.horizon)
        step = float(self.cfg.descend_mps) / self.control_hz
        released = self.controller.state.released
        sign = 1.0 if released and self.cfg.retreat else (0.0 if released else -1.0)
        z = float(view.ee_z_m) + sign * step * np.arange(1, n + 1)
        out = np.empty((n, 5))
        out[:, 0], out[:, 1] = self.start_xy_m
        out[:, 2] = z
        out[:, 3] = self.start_yaw_rad
        out[:, 4] = 0.0 if released else 1.0
        return out

    def act(self, obs: Observation) -> Action:
        """One 10 Hz action: the rules' preemption, else the next queued chunk action shaped by the rules."""
        if self.done:
            raise RuntimeError("null policy: act() after done; call reset() for the next step")
        view = ProprioView(np.asarray(obs.proprio.as_array(), dtype=np.float64))
        stop = self.controller.preempt(view)
        if stop is not None:
            return stop
        return self._next_action(view, lambda: self.chunk(view), int(self.cfg.action_horizon))
