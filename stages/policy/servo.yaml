# The pixel-geometry baseline of issue #15: the target pose from pixels only (the alignment's M_ref, workspace depth,
# the fixed calibration, tau), then the scripted expert's waypoints to it. A non-learned reference from the same
# observations as the learned policy.
#   brickcraft run recipes/castle.yaml policy=servo
_stage_: policy.servo
method: face          # reference top-face centre: face (the camera-side face of the known box) | top (top-most points)
snap: true            # snap the target onto the baseplate's stud grid (the plate pose is fixed calibration)
z_from: plan          # the reference's height: plan (its designed layer) | pixels (depth)
perception:           # phases whose grounding gives M_ref where the loop has no perception (as diffusion.yaml)
  segmentation: {_stage_: segmentation.color}
  alignment: {_stage_: alignment.ecc}
  tracking: {_stage_: tracking.reseg}
  overlay: {_stage_: overlay.dim, floor: 0.25, ramp_px: 10.0}
waypoints:            # the scripted expert's heights, speeds and holds (stages/policy/scripted.yaml)
  clearance_m: 0.05
  align_height_m: 0.006
  touch_height_m: 0.001
  press_depth_m: 0.0015
  speed_mps: 0.3
  align_speed_mps: 0.08
  press_speed_mps: 0.01
  press_hold: 3
  release_hold: 2
  press_force_n: 10.0
  retreat_m: 0.06
pixel_uv: [0.0, 1.0]   # where pixel (i, j) is sampled, (u - j, v - i): the renderer's measured sampling; [0.5, 0.5]: the pixel centre (before issue 16)
