"""The PyBullet world of BrickCraft.

Modules: ``geometry`` (world frame, grid <-> metres), ``camera`` (CameraModel, Frame, nominal camera),
``meshes`` (trimesh brick/baseplate meshes, cached), ``robot`` (the Panda: IK, gripper, wrist sensor),
``interlock`` (Duplo engagement, clutch, breaking), ``world`` (the World facade over ``scene``, ``grasp``,
``control``, ``sensing`` and the privileged ``truth``; ``config``: WorldConfig),
``trial`` (seeded randomization of a trial's scene), ``record`` (rerun / step pictures), ``press``,
``trajectory``, ``lowpoly``. The world only: the closed loop that drives it is :mod:`brickcraft.execution`.
"""
