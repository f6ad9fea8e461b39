"""Scripted assembly expert: sparse waypoints from simulator state, joined by a min-jerk path at 10 Hz.

The paper's demonstrations are teleoperated waypoints replayed smoothly; this expert computes them from
the simulator: the target grid pose (reference brick's engaged pose + tau), the held brick's actual offset in
the hand, and the structure's height. Waypoints: ``lift`` (clear of the structure) -> ``above`` the target ->
``aligned`` just above the studs (then slowly to ``touch_height_m`` above them) -> ``press`` (slow, towards slightly below the seated height, held; force-guarded:
once the wrist force reaches ``press_force_n`` it goes no lower) -> ``release``
-> ``retreat``. Waypoint noise (``noise_*``) varies demonstrations; ``align_noise_mm`` perturbs the aligned
and press waypoints themselves (keep it below the capture tolerance for successful demonstrations).

DART-style recovery data (``dart_xy_mm`` > 0): during ``above`` and ``aligned`` the *executed* x/y command is the
planned one plus a slowly varying offset (an AR(1) process per cycle, correlation ``dart_corr``, stationary std
``dart_xy_mm``), faded to zero as the held brick's bottom comes within ``dart_clear_m`` (+ ``dart_fade_m`` ramp)
of the structure's top, so the perturbation never pushes the brick into a neighbour; ``label`` keeps the planned
(unperturbed) action, which is what a recorder should store. A policy trained on it sees off-target states
during the descent and the expert's correction back, instead of only on-target states.

Recovery from another policy's state (``recover_clearance_m`` > 0; the DAgger-style takeover of
:mod:`brickcraft.data.takeover`): the expert plans from wherever that policy left the held brick. Within
``recover_tol_mm`` of the aligned x/y and above the touch height it goes straight on to the studs and presses; farther
off it lifts only until the held brick's bottom is ``recover_clearance_m`` above the structure's top (not the full
``clearance_m``), moves over the target and descends. So the recorded correction is the one that state needs.

Interface as a policy: ``reset(ctx, obs, privileged)``, then ``act(obs) -> Action`` once per control cycle until
``done``. ``views`` lists the camera views it needs (none).

PRIVILEGED: the expert is a demonstrator, not a skill under the observation contract. It plans from ground truth
(the reference's engaged pose, the trial's placement offset, the held brick's pose in the hand, the structure's
height) through the :class:`~brickcraft.sim.privileged.Privileged` handle (``privileged = True``: the execution
layer hands it over and the run reports ``privileged: 1``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brickcraft.bricks.model import Brick
from brickcraft.sim.geometry import STUD_HEIGHT_M, brick_pose_m, quat_yaw_rad
from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.sim.privileged import Privileged
from brickcraft.sim.trajectory import Waypoint, sample_min_jerk


@dataclass
class ScriptedConfig:
    """Expert parameters (metres, m/s, degrees, cycles)."""

    clearance_m: float = 0.05
    align_height_m: float = 0.006
    touch_height_m: float = 0.001
    press_depth_m: float = 0.0015
    speed_mps: float = 0.3
    align_speed_mps: float = 0.08
    press_speed_mps: float = 0.01
    press_hold: int = 3
    release_hold: int = 2
    press_force_n: float = 10.0
    retreat_m: float = 0.06
    noise_xy_mm: float = 0.0
    noise_z_mm: float = 0.0
    noise_yaw_deg: float = 0.0
    align_noise_mm: float = 0.0
    dart_xy_mm: float = 0.0
    dart_corr: float = 0.85
    dart_clear_m: float = 0.004
    dart_fade_m: float = 0.01
    recover_clearance_m: float = 0.0
    recover_tol_mm: float = 1.0


class PolicyDone(RuntimeError):
    """Raised when ``act`` is called on a finished policy."""


def target_brick(step, priv: Privileged) -> Brick:
    """The target's grid brick (design frame): tau applied to the reference's *engaged* pose, else its design pose."""
    tgt = step.tgt
    if step.ref is not None and step.tau is not None:
        eng = priv.engaged().get(step.ref.id)
        ref = step.ref
        if eng is not None:
            # a reference's engaged rot is its design rot modulo its symmetry (a square brick seats at any quarter
            # turn, a 2x4 at either half turn): tau's turn was taken from the design rot
            sym = 1 if ref.type.length == ref.type.width else 2
            rot = ref.rot if (eng[1] - ref.rot) % sym == 0 else eng[1]
            ref = ref.moved(eng[0], rot)
        pos, rot = step.tau.apply(ref)
        return tgt.moved(pos, rot)
    return tgt


def hand_target_for(priv: Privileged, brick_centre_m: np.ndarray, brick_yaw: float,
                    brick_id: str, grasp_axis: str | None = None) -> tuple[np.ndarray, float]:
    """EE (position, yaw) that puts the held brick at (centre, yaw), given its current offset in the hand;
    ``grasp_axis``: the world axis the plan wants the fingers to close along (x | y), where the brick's symmetry
    leaves a choice."""
    ee, _ = priv.ee_pose()
    tool_yaw = priv.ee_yaw()
    bpos, bq = priv.brick_pose(brick_id)
    by = quat_yaw_rad(bq)
    bt = priv.brick_type(brick_id)
    period = math.pi / 2 if bt.length == bt.width else math.pi
    # among the symmetric target yaws, the one that leaves the fingers closing across the seat as the pick's
    # convention has it (tool yaw nearest the seat's grasp yaw, modulo the fingers' half turn): a square brick
    # picked across its other side (the pixel pick may, to clear a neighbour) turns the hand a quarter more
    # rather than close the fingers along the row; otherwise the turn nearest the brick's current yaw
    d0 = (brick_yaw - by + period / 2) % period - period / 2
    want = brick_yaw if period == math.pi else (brick_yaw + math.pi / 4) % (math.pi / 2) - math.pi / 4
    if grasp_axis is not None:  # the plan's closing axis: tool yaw 0 (fingers along y) or 90 deg (along x)
        want = 0.0 if grasp_axis == "y" else math.pi / 2

    def off_axis(d: float) -> float:
        return abs((tool_yaw + d - want + math.pi / 2) % math.pi - math.pi / 2)

    d = min((d0 + k * period for k in (-1, 0, 1)), key=lambda v: (round(off_axis(v), 6), abs(v)))
    new_tool_yaw = tool_yaw + d
    c, s = math.cos(-tool_yaw), math.sin(-tool_yaw)
    off = np.asarray(bpos) - ee
    local = np.array([c * off[0] - s * off[1], s * off[0] + c * off[1], off[2]])
    c2, s2 = math.cos(new_tool_yaw), math.sin(new_tool_yaw)
    world_off = np.array([c2 * local[0] - s2 * local[1], s2 * local[0] + c2 * local[1], local[2]])
    return np.asarray(brick_centre_m) - world_off, new_tool_yaw


class ScriptedExpert:
    """The scripted assembly policy."""

    views: tuple[str, ...] = ()
    #: the execution layer passes the privileged handle to ``reset`` (and reports the run privileged)
    privileged: bool = True

    def __init__(self, config: ScriptedConfig | None = None, seed: int = 0) -> None:
        self.cfg = config or ScriptedConfig()
        self.rng = np.random.default_rng(seed)
        self._plan: list = []
        self._i = 0
        self.phase = ""
        self.target: Brick | None = None
        self._z_floor: float | None = None
        self._last_z: float | None = None
        self._top_z = 0.0
        self._bottom_below_ee = 0.0
        self._dart = np.zeros(2)
        self.label: Action | None = None
        #: recovery mode: the x/y distance from the aligned pose it planned from (mm)
        self.recover_offset_mm: float | None = None

    @property
    def done(self) -> bool:
        return self._i >= len(self._plan)

    def waypoints(self, step, priv: Privileged, commanded: tuple[np.ndarray, float] | None) -> list[Waypoint]:
        """Sparse waypoints for placing the held brick of ``step`` (``commanded``: the arm's last command)."""
        cfg, rng = self.cfg, self.rng
        held = priv.held_brick()
        if held is None:
            raise RuntimeError("scripted expert: no brick is held")
        self.target = target_brick(step, priv)
        centre, quat = brick_pose_m(self.target, priv.offset)
        yaw = quat_yaw_rad(quat)
        ee_pos, seat_yaw = hand_target_for(priv, centre, yaw, held, getattr(step, "grasp_axis", None))
        top_z = priv.structure_top_z()
        bt = self.target.type
        held_bottom_below_ee = float(ee_pos[2] - (centre[2] - bt.height_m / 2))
        safe_z = max(top_z + cfg.clearance_m + held_bottom_below_ee, float(ee_pos[2]) + cfg.clearance_m)
        self._top_z, self._bottom_below_ee = float(top_z), held_bottom_below_ee

        def n(scale_mm):
            return rng.normal(0.0, scale_mm / 1000.0, 3) if scale_mm > 0 else np.zeros(3)

        free_noise = np.r_[n(cfg.noise_xy_mm)[:2], n(cfg.noise_z_mm)[2]]
        yaw_noise = math.radians(rng.normal(0.0, cfg.noise_yaw_deg)) if cfg.noise_yaw_deg > 0 else 0.0
        align = np.r_[n(cfg.align_noise_mm)[:2], 0.0]
        cur, _ = priv.ee_pose()
        cur_yaw = commanded[1] if commanded is not None else priv.ee_yaw()
        aligned = ee_pos + align + np.array([0, 0, STUD_HEIGHT_M + cfg.align_height_m])
        touch = ee_pos + align + np.array([0, 0, STUD_HEIGHT_M + cfg.touch_height_m])
        press = ee_pos + align - np.array([0, 0, cfg.press_depth_m])
        above = np.array([ee_pos[0], ee_pos[1], safe_z]) + free_noise
        retreat = press + np.array([0, 0, cfg.retreat_m]) + free_noise
        if cfg.recover_clearance_m > 0:
            return self._recovery(cur, cur_yaw, seat_yaw, ee_pos, aligned, touch, press, retreat, float(top_z),
                                  held_bottom_below_ee, free_noise)
        return [
            Waypoint(np.array([cur[0], cur[1], max(safe_z, cur[2])]), cur_yaw, 1.0, cfg.speed_mps, name="lift"),
            Waypoint(above, seat_yaw + yaw_noise, 1.0, cfg.speed_mps, name="above"),
            Waypoint(aligned, seat_yaw, 1.0, cfg.align_speed_mps, hold=1, name="aligned"),
            Waypoint(touch, seat_yaw, 1.0, cfg.align_speed_mps, name="aligned"),
            Waypoint(press, seat_yaw, 1.0, cfg.press_speed_mps, hold=cfg.press_hold, name="press"),
            Waypoint(press, seat_yaw, 0.0, cfg.press_speed_mps, hold=cfg.release_hold, name="release"),
            Waypoint(retreat, seat_yaw, 0.0, cfg.speed_mps, name="retreat"),
        ]

    def _recovery(self, cur: np.ndarray, cur_yaw: float, seat_yaw: float, ee_pos: np.ndarray, aligned: np.ndarray,
                  touch: np.ndarray, press: np.ndarray, retreat: np.ndarray, top_z: float, bottom_below_ee: float,
                  free_noise: np.ndarray) -> list[Waypoint]:
        """Waypoints from another policy's state (see the module docstring): on to the studs when close, else a low
        lift, a move over the target and the descent."""
        cfg = self.cfg
        off_mm = float(np.hypot(*(np.asarray(cur[:2]) - ee_pos[:2]))) * 1000.0
        self.recover_offset_mm = off_mm
        tail = [Waypoint(press, seat_yaw, 1.0, cfg.press_speed_mps, hold=cfg.press_hold, name="press"),
                Waypoint(press, seat_yaw, 0.0, cfg.press_speed_mps, hold=cfg.release_hold, name="release"),
                Waypoint(retreat, seat_yaw, 0.0, cfg.speed_mps, name="retreat")]
        if off_mm <= cfg.recover_tol_mm and cur[2] >= touch[2]:
            head = [Waypoint(aligned, seat_yaw, 1.0, cfg.align_speed_mps, hold=1, name="aligned")] \
                if cur[2] > aligned[2] else []
            return head + [Waypoint(touch, seat_yaw, 1.0, cfg.align_speed_mps, name="aligned")] + tail
        low_z = max(top_z + cfg.recover_clearance_m + bottom_below_ee, float(aligned[2]) + cfg.recover_clearance_m)
        above = np.array([ee_pos[0], ee_pos[1], max(low_z, min(float(cur[2]), low_z + cfg.clearance_m))])
        above[:2] += free_noise[:2]
        return [Waypoint(np.array([cur[0], cur[1], max(low_z, float(cur[2]))]), cur_yaw, 1.0, cfg.speed_mps,
                         name="lift"),
                Waypoint(above, seat_yaw, 1.0, cfg.speed_mps, name="above"),
                Waypoint(aligned, seat_yaw, 1.0, cfg.align_speed_mps, hold=1, name="aligned"),
                Waypoint(touch, seat_yaw, 1.0, cfg.align_speed_mps, name="aligned")] + tail

    def reset(self, ctx: StepContext, obs: Observation, privileged: Privileged) -> None:
        """Plan the motion for the step of ``ctx`` from the ground truth now (``privileged``)."""
        wps = self.waypoints(ctx.step, privileged, obs.commanded)
        cur, _ = privileged.ee_pose()
        cur_yaw = obs.commanded[1] if obs.commanded is not None else privileged.ee_yaw()
        self._plan = sample_min_jerk(cur, cur_yaw, wps, ctx.calibration.control_hz)
        self._i = 0
        self._z_floor: float | None = None
        self._dart = np.zeros(2)
        self.label = None

    def _dart_offset(self, name: str, p: np.ndarray) -> np.ndarray:
        """The executed-minus-planned x/y offset of this cycle (metres; zero unless ``dart_xy_mm`` > 0)."""
        cfg = self.cfg
        if cfg.dart_xy_mm <= 0:
            return np.zeros(2)
        a = float(cfg.dart_corr)
        self._dart = a * self._dart + math.sqrt(1.0 - a * a) * self.rng.normal(0.0, cfg.dart_xy_mm / 1000.0, 2)
        if name not in ("above", "aligned"):
            return np.zeros(2)
        bottom_z = float(p[2]) - self._bottom_below_ee
        w = (bottom_z - self._top_z - cfg.dart_clear_m) / max(cfg.dart_fade_m, 1e-9)
        return float(np.clip(w, 0.0, 1.0)) * self._dart

    def act(self, obs=None) -> Action:
        """The next 10 Hz action."""
        if self.done:
            raise PolicyDone("scripted expert: trajectory finished; call reset() for the next step")
        p, y, g, name = self._plan[self._i]
        self._i += 1
        self.phase = name
        p = np.asarray(p, dtype=float).copy()
        # force-guarded press: once the wrist feels press_force_n, go no lower (press until it clicks)
        if name == "press" and self._z_floor is None and obs is not None and \
                float(obs.proprio.wrist_force_n[2]) >= self.cfg.press_force_n:
            self._z_floor = float(self._last_z if self._last_z is not None else p[2])
        if self._z_floor is not None and name in ("press", "release"):
            p[2] = max(p[2], self._z_floor)
        self._last_z = float(p[2])
        self.label = Action(p, float(y), float(g))
        executed = p.copy()
        executed[:2] += self._dart_offset(name, p)
        return Action(executed, float(y), float(g))
