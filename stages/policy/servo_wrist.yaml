# The servo baseline refined by a close look of the wrist camera (issue 15 control): the coarse target from the
# workspace frame, then the hand camera straight above the reference finds its top face (its designed height,
# colour and the coarse estimate), the target = that + tau, snapped to the stud grid; the expert's waypoints.
#   brickcraft run recipes/eval_controls.yaml "+policy@policies.servo_wrist=servo_wrist" "controls=[servo,servo_wrist]"
_stage_: policy.servo_wrist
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
look_camera_height_m: 0.16   # hand camera above the reference's top at the look
radius_m: 0.045              # the reference's top face within this of the coarse estimate
