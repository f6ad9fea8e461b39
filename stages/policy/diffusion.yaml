# BrickCraft's learned assembly skill: the tau-conditioned diffusion policy from a checkpoint (docs/learned.md).
#   brickcraft run recipes/castle.yaml policy=diffusion policy.checkpoint=outputs/train/.../policy.pt
_stage_: policy.diffusion
checkpoint: brickcraft/skills/weights/policy_small_dim.pt  # committed (docs/learned.md); relative to cwd or repo root
preset: small         # config the checkpoint must match (small | resnet18; "" = accept any)
policy: {}            # nested overrides of the preset (must match the checkpoint too)
overlay: dim          # situated manual: dim | bbox (must match the training layer)
floor: 0.25           # dim overlay: brightness outside the masks
ramp_px: 10.0         # dim overlay: ramp from the mask boundary
thickness: 1          # bbox overlay: line width
segmenter: color      # first-frame segmentation: color (as augmentation) | unet
fallback_segmenter: unet  # tried when grounding fails (grey bricks defeat color); "" = none
segmenter_checkpoint: brickcraft/perception/weights/unet_seg_held.pt
tracker: reseg        # reseg | flow
min_align_score: 0.0  # ECC grounding below this counts as a perception failure
open_below: 0.5       # gripper command below this = open (the release)
press_force_n: 10.0   # wrist force z marking the press phase; the force guard's threshold
force_guard: true     # commanded height no lower than at first contact (the expert's force-guarded press)
guard_cycles: 2       # consecutive cycles of press_force_n that count as contact (not an inertial spike)
retreat_m: 0.06       # done: risen this much above the release height (the expert retreats 6 cm: a clear view for the post-condition) ...
retreat_cycles: 20    # ... or this many cycles after the release
max_cycles: 150       # done after this many cycles regardless
execute_steps: 0      # actions run per predicted chunk (0 = the checkpoint's action_horizon)
max_step_m: 0.01      # velocity limit: a command stays within this of the EE (m per 10 Hz cycle; 0 = off)
samples: 4            # chunks denoised per prediction (batched); their per-step median is executed
noise_scale: 1.0      # initial-noise scale of each chain but x/y (sampling temperature; 0 = deterministic)
noise_scale_xy: 0.3   # the same for the x/y offsets (colder: less x/y drift; docs/learned.md)
press_timeout: 8      # release after this many cycles of a full press (wrist >= press_force_n); 0 = off
contact_press: true   # in contact: pushes bounded to max_press_m, a held height below press_force_n pushes press_step_m
contact_n: 3.0        # wrist force z that counts as contact
press_step_m: 0.001
max_press_m: 0.002
contact_xy: policy    # in contact: the network's x/y | follow: the EE's own (laterally compliant press)
max_push_n: 12.0      # guarded move: the arm stops descending once the support pushes back harder (N; 0 = off)
slow_zone_m: 0.008    # planned-contact slow zone: this high above the planned touch-down, descend <= slow_step_m/cycle (0 = off)
slow_step_m: 0.0015
release_below: 0.9    # after contact, a gripper command below this is the release, latched open (0 = off)
hold_until_contact: true  # with release_below: no release before the held brick has touched anything
abort_on_loss: true   # end the skill once the fingers close past the held brick (it slipped out)
loss_opening_m: 0.005
handover: above       # carry the picked brick above its target first (where demos start) | none
handover_min_m: 0.03  # no carry when already this close
num_threads: 1
seed: 0
