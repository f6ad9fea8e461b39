"""The PyBullet world of BrickCraft.

Modules: ``geometry`` (world frame, grid <-> metres), ``camera`` (CameraModel, Frame, nominal camera),
``meshes`` (trimesh brick/baseplate meshes, cached), ``robot`` (the Panda: IK, gripper, wrist sensor),
``interlock`` (Duplo engagement, clutch, breaking), ``world`` (World, WorldConfig, Action, Proprio),
``trial`` (seeded randomization), ``execute`` (run_step, execute_plan, run_skill_trial), ``jobs`` (picklable
process-pool jobs), ``record`` (rerun / step pictures), ``bench`` and ``measure`` (CLIs), ``stages`` (engine).
"""
