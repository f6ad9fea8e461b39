# Ablation: boxes around the reference, gripper and target masks.
_stage_: overlay.bbox
thickness: 1
