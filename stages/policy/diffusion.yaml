# BrickCraft's learned assembly skill: the tau-conditioned diffusion policy from a checkpoint (docs/learned.md).
#   brickcraft run recipes/castle.yaml policy=diffusion policy.checkpoint=outputs/train/.../policy.pt
#   brickcraft run recipes/castle.yaml policy.rules.press_timeout.enabled=false policy.sampler.samples=1
_stage_: policy.diffusion
checkpoint: brickcraft/skills/weights/policy_small_look_abs3.pt  # committed (docs/learned.md); relative to cwd or repo root
                      # (policy_small_look_abs2.pt: the same network with its first head; policy_small_dim.pt: the
                      # staging-start design, preset small, approach staging)
preset: small_look_target_abs  # config the checkpoint must match (small | small_look_target_abs | resnet18 | ...;
                      # "" = accept any)
policy: {}            # nested overrides of the preset (must match the checkpoint too)
overlay: dim          # situated manual: dim | bbox (must match the training layer)
# The policy reads the situated manual of the loop's perception (one pass per frame, obs.manual). Where the loop
# has no perception nodes (single-step trials, training rollouts) the execution layer runs these phases, the ones
# augmentation made the training manuals with (option dicts as in stages/<group>/; castle.yaml uses its own).
perception:
  segmentation: {_stage_: segmentation.color}
  alignment: {_stage_: alignment.ecc}
  tracking: {_stage_: tracking.reseg}
  overlay: {floor: 0.25, ramp_px: 10.0}  # fields of overlay.<overlay> (bbox: {thickness: 1})
handover: staging     # after the pick: to a staging pose drawn independently of the target (issue 15) |
                      # above: PRIVILEGED carry above the target (the old protocol) | none: start at the feeder
handover_min_m: 0.03  # no carry when already this close
num_threads: 1
seed: 0
approach: look        # staging: the network drives the whole skill from its start | coarse: a non-learned coarse
                      # approach (the servo's pixel estimate, unsnapped) first carries the brick to a hover above it
                      # and the network takes over there (skills/approach.py; needs a checkpoint trained on hover demos)
                      # | look: the same estimate, a carry to the wrist servo's look pose, the hand camera's window
                      # there kept for the network, which works in the look frame (skills/look.py; look demos)
coarse:               # the coarse approach (used with approach: coarse)
  clearance_m: 0.05   # the held brick's bottom above the structure's designed top at the hover
  speed_mps: 0.3
  hold: 2             # cycles held at the hover before the hand-over
  method: face        # the servo's estimate of the reference's top face: face | top (never snapped)
look:                 # the look approach (used with approach: look)
  camera_height_m: 0.16  # the hand camera above the reference's designed top at the look pose
  clearance_m: 0.05   # the held brick's bottom at least this above the structure's designed top
  speed_mps: 0.3
  hold: 2             # cycles held at the look pose before the window is kept and the network takes over
  method: face        # the servo's estimate of the reference's top face: face | top (never snapped)
snap_target: false   # a target-head checkpoint's target frame snapped to the baseplate's stud lattice (fixed
                     # calibration and the target's designed footprint, as servo_wrist snaps its target)
ablations: []        # controls (issue 15): wrong_tau (another skill's tau) | blank_manual (uniform manual) |
                     # blank_look (uniform look window)
sampler:              # how each action chunk is drawn (not a controller rule)
  samples: 4          # chunks denoised per prediction (batched); their per-step median is executed
  noise_scale: 1.0    # initial-noise scale of each chain but x/y (sampling temperature; 0 = deterministic)
  noise_scale_xy: 0.3 # the same for the x/y offsets (colder: less x/y drift; docs/learned.md)
  execute_steps: 0    # actions run per predicted chunk (0 = the checkpoint's action_horizon)
  denoise_steps: 0    # DDIM steps per chunk (0 = the checkpoint's, 10); fewer is faster
  trace: true         # the U-Net as a frozen TorchScript trace (same chunks to ~1e-6, faster); false = eager
signals:              # what the rules read from the observation, shared by all of them
  open_below: 0.5     # gripper command below this = open (the release)
  contact_n: 3.0      # wrist force z that counts as touching
  press_force_n: 10.0 # wrist force z of a full press (press phase, force guard, press timeout)
  contact_cycles: 2   # consecutive cycles of such a force that count (not an inertial spike)
rules:                # the controller rules, applied in this order to every command (docs/learned.md)
  grasp_loss:         # end the skill once the fingers close past the held brick (it slipped out)
    enabled: true
    opening_m: 0.005
  release_latch:      # after contact, a gripper command below `below` is the release, latched open
    enabled: true
    below: 0.9
  hold_until_contact: # no release before the held brick has touched anything
    enabled: true
  press_timeout:      # release after this many cycles of a full press
    enabled: true
    cycles: 8
  velocity_limit:     # a command stays within max_step_m of the EE (m per 10 Hz cycle)
    enabled: true
    max_step_m: 0.01
  slow_zone:          # within zone_m above the planned touch-down, descend <= step_m per cycle
    enabled: true
    zone_m: 0.008
    step_m: 0.0015
  contact_press:      # in contact: pushes bounded to max_depth_m, a held height below a full press pushes step_m
    enabled: true
    step_m: 0.001
    max_depth_m: 0.002
    xy: policy        # in contact: the network's x/y | follow: the EE's own (laterally compliant press)
  force_guard:        # commanded height no lower than at first full press (the expert's force-guarded press)
    enabled: true
  guarded_move:       # the arm stops descending once the support pushes back harder than max_push_n (N)
    enabled: true
    max_push_n: 12.0
  termination:        # done: risen retreat_m above the release height, or retreat_cycles after it, or max_cycles
    retreat_m: 0.06   # the expert retreats 6 cm: a clear view for the post-condition
    retreat_cycles: 20
    max_cycles: 150
