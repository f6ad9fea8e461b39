# BrickCraft's learned assembly skill: the tau-conditioned diffusion policy from a checkpoint (docs/learned.md).
#   brickcraft run recipes/castle.yaml policy=diffusion policy.checkpoint=outputs/train/.../policy.pt
_stage_: policy.diffusion
checkpoint: ""        # policy .pt (relative to the working directory or the repository root)
preset: small         # config the checkpoint must match (small | resnet18; "" = accept any)
policy: {}            # nested overrides of the preset (must match the checkpoint too)
overlay: dim          # situated manual: dim | bbox (must match the training layer)
floor: 0.25           # dim overlay: brightness outside the masks
ramp_px: 10.0         # dim overlay: ramp from the mask boundary
thickness: 1          # bbox overlay: line width
segmenter: color      # first-frame segmentation: color | unet
segmenter_checkpoint: ""
tracker: reseg        # reseg | flow
min_align_score: 0.0  # ECC grounding below this counts as a perception failure
open_below: 0.5       # gripper command below this = open (the release)
press_force_n: 10.0   # wrist force z marking the press phase; the force guard's threshold
force_guard: true     # commanded height no lower than at first contact (the expert's force-guarded press)
guard_cycles: 2       # consecutive cycles of press_force_n that count as contact (not an inertial spike)
retreat_m: 0.02       # done: risen this much above the release height ...
retreat_cycles: 12    # ... or this many cycles after the release
max_cycles: 150       # done after this many cycles regardless
execute_steps: 0      # actions run per predicted chunk (0 = the checkpoint's action_horizon)
handover: above       # carry the picked brick above its target first (where demos start) | none
handover_min_m: 0.03  # no carry when already this close
num_threads: 1
seed: 0
