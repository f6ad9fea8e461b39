"""BrickCraft: plan, ground, learn and evaluate interlocking brick assembly in PyBullet."""

__version__ = "0.1.0"
