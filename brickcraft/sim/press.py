"""Insertion-press check in the simulator: does a structure take a downward press on one brick?

The scripted expert presses a brick home with up to ~10 N (its force guard). A structure whose lower bricks
cannot carry that (an unsupported cantilever, a long lean) breaks when the target is inserted. The check builds
the structure locked at the nominal placement and loads the target with the press for a few physics steps,
through the interlocking model's load bookkeeping (the same rule that breaks connections during execution).
"""

from __future__ import annotations

from brickcraft.bricks.model import Structure


class PressChecker:
    """Reusable checker (one PyBullet world, rebuilt bricks per call); use as a context manager or ``close()``.

    Args:
        force_n: the downward press on the target, N.
        steps: physics steps the press is held (the interlock checks loads every few steps).
    """

    def __init__(self, force_n: float = 10.0, steps: int = 12) -> None:
        from brickcraft.sim.world import World, WorldConfig

        self.force_n = float(force_n)
        self.steps = int(steps)
        self.world = World(WorldConfig())

    def __call__(self, after: Structure, target_id: str) -> bool:
        """True when every brick of ``after`` is still engaged at its pose after pressing ``target_id``."""
        w = self.world
        for bid in list(w.bodies):
            w.remove_brick(bid)
        w.interlock.events.clear() if hasattr(w.interlock, "events") else None
        for b in after.bricks:
            w.add_brick(b, locked=True)
        before = w.engaged()
        for _ in range(self.steps):
            w.push(target_id, (0.0, 0.0, -self.force_n))
            w.step_physics(1)
        return w.engaged() == before and len(before) == len(after)

    def close(self) -> None:
        self.world.close()

    def __enter__(self) -> "PressChecker":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
