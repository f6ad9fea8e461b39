# The null control of issue #15: the learned policy's closed loop and controller rules with the network replaced by
# "descend straight down from the start" (x/y/yaw of the start kept, gripper closed; after the rules' release it
# rises). It reads no image, no tau, no target: on an honest protocol it must fail (<= 10 %).
#   brickcraft run recipes/castle.yaml policy=null
_stage_: policy.null
descend_mps: 0.08     # the demonstrations' descent to the studs (ScriptedConfig.align_speed_mps)
retreat: true         # after the release, rise at the same speed (a trained network retreats after letting go)
horizon: 16           # actions per "network" chunk, as the learned policy's prediction horizon
action_horizon: 8     # actions executed per chunk
approach: staging       # staging: the network drives the whole skill from its start | coarse: a non-learned coarse
                      # approach (the servo's pixel estimate, unsnapped) first carries the brick to a hover above it
                      # and the descent starts there: the control of a coarse learned skill
coarse:               # the coarse approach (used with approach: coarse)
  clearance_m: 0.05   # the held brick's bottom above the structure's designed top at the hover
  speed_mps: 0.3
  hold: 2             # cycles held at the hover before the hand-over
  method: face        # the servo's estimate of the reference's top face: face | top (never snapped)
signals:              # as stages/policy/diffusion.yaml (the same rules read the same signals)
  open_below: 0.5
  contact_n: 3.0
  press_force_n: 10.0
  contact_cycles: 2
rules:                # as stages/policy/diffusion.yaml; any leaf by its dotted key, e.g. policy.rules.slow_zone.step_m
  grasp_loss: {enabled: true, opening_m: 0.005}
  release_latch: {enabled: true, below: 0.9}
  hold_until_contact: {enabled: true}
  press_timeout: {enabled: true, cycles: 8}
  velocity_limit: {enabled: true, max_step_m: 0.01}
  slow_zone: {enabled: true, zone_m: 0.008, step_m: 0.0015}
  contact_press: {enabled: true, step_m: 0.001, max_depth_m: 0.002, xy: policy}
  force_guard: {enabled: true}
  guarded_move: {enabled: true, max_push_n: 12.0}
  termination: {retreat_m: 0.06, retreat_cycles: 20, max_cycles: 150}
