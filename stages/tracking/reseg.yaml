# Mask tracking (reseg): keeps reference, gripper and target masks current every control cycle.
_stage_: tracking.reseg
segmenter: unet
checkpoint: ""
max_jump_px: 12.0
min_area_px: 3
reseed_every: 5
flow_preset: ultrafast
clip_ref_to_structure: true
flow_finest_scale: 0
