"""Min-jerk Cartesian trajectories through sparse waypoints, sampled at the control rate."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Waypoint:
    """A Cartesian waypoint: EE position float[3] (m), yaw (rad), gripper (0..1), and the max speed to reach it.

    Attributes:
        pos_m: grasp-point position.
        yaw_rad: tool yaw.
        gripper: gripper command held while moving to it.
        speed_mps: cruise speed used to time the segment leading to it.
        hold: extra control cycles spent at the waypoint.
        name: label (``above``, ``aligned``, ``press``, ...).
    """

    pos_m: np.ndarray
    yaw_rad: float
    gripper: float
    speed_mps: float = 0.15
    hold: int = 0
    name: str = ""


def min_jerk(s: np.ndarray) -> np.ndarray:
    """Min-jerk time scaling 10 s^3 - 15 s^4 + 6 s^5 for s in [0, 1]."""
    s = np.clip(s, 0.0, 1.0)
    return s ** 3 * (10 - 15 * s + 6 * s * s)


def sample_min_jerk(start_pos_m, start_yaw: float, waypoints: list[Waypoint], rate_hz: float = 10.0,
                    yaw_speed_rps: float = 1.0) -> list[tuple[np.ndarray, float, float, str]]:
    """Sample a piecewise min-jerk path (rest to rest at each waypoint) at ``rate_hz``.

    Returns:
        One (pos_m float[3], yaw_rad, gripper, waypoint name) per control cycle.
    """
    out = []
    p0, y0 = np.asarray(start_pos_m, dtype=float), float(start_yaw)
    for wp in waypoints:
        p1 = np.asarray(wp.pos_m, dtype=float)
        dist = float(np.linalg.norm(p1 - p0))
        dyaw = float((wp.yaw_rad - y0 + np.pi) % (2 * np.pi) - np.pi)
        # a min-jerk segment peaks at 1.875x its mean speed
        dur = max(dist * 1.875 / max(wp.speed_mps, 1e-6), abs(dyaw) * 1.875 / yaw_speed_rps, 1.0 / rate_hz)
        n = max(1, int(np.ceil(dur * rate_hz)))
        s = min_jerk(np.arange(1, n + 1) / n)
        for si in s:
            out.append((p0 + si * (p1 - p0), y0 + si * dyaw, wp.gripper, wp.name))
        out.extend([(p1.copy(), y0 + dyaw, wp.gripper, wp.name)] * wp.hold)
        p0, y0 = p1, y0 + dyaw
    return out


def run_waypoints(world, waypoints: list[Waypoint], max_cycles: int | None = None) -> int:
    """Drive a world through a min-jerk path from its current EE pose; returns the control cycles used."""
    from brickcraft.sim.interface import Action

    pos, _ = world.robot.ee_pose()
    start_yaw = world._last_target[1] if world._last_target is not None else world.robot.ee_yaw()
    samples = sample_min_jerk(pos, start_yaw, waypoints, world.cfg.control_hz)
    if max_cycles is not None:
        samples = samples[:max_cycles]
    for p, y, g, _ in samples:
        world.step(Action(p, y, g))
    return len(samples)
