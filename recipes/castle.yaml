# Build the castle (11 bricks) with the robot: plan -> first brick by hand -> per step: pick -> assembly skill ->
# post-condition -> next (retries on a failed post-condition).
#   brickcraft run recipes/castle.yaml                       # one seeded trial (placement, camera, light)
#   brickcraft run recipes/castle.yaml seed=3 policy=scripted   # the scripted expert instead of the learned skill
#   brickcraft run recipes/castle.yaml -m seed=0,1,2,3,4,5   # six trials, one run folder each
# Execution by pixels (docs/pixels.md): each step is grounded in the workspace image (U-Net segmentation, ECC
# alignment), tracked every control cycle (situated manual in run.rrd, sheets/step_XX.png per step) and checked
# by the visual post-condition, which decides the retries. Each phase is a registered stage that the loop calls
# through its ports (docs/engine.md "Phases"); swap any part for any stage whose ports fit, also a plugin's:
#   brickcraft run recipes/castle.yaml segmentation=oracle tracking=oracle verification=oracle  # simulator state
#   brickcraft run recipes/castle.yaml segmentation=color tracking=reseg overlay=bbox
#   brickcraft run recipes/castle.yaml segmentation=mine   # stages/segmentation/mine.yaml: _stage_: mypkg.seg
# pyramid.yaml, stairs.yaml and house.yaml reuse this recipe with another design.
defaults:
  - reasoning: paper
  - policy: diffusion   # the committed learned skill (docs/learned.md); policy=scripted: the expert
  - pick: pose
  - sim: execute_plan
  - segmentation: unet
  - alignment: ecc
  - tracking: flow
  - overlay: dim
  - verification: visual
  - _self_

name: castle
seed: 0
design: designs/castle.yaml

pipeline:
  load: {stage: design.load, config: {path: "${design}"}}
  plan: {uses: reasoning, in: {structure: load.structure}}
  policy: {uses: policy}
  pick: {uses: pick}
  perception:  # the phases execute calls per step / per control cycle (validated against their ports)
    stage: perception.pipeline
    config: {segmentation: "${segmentation}", alignment: "${alignment}", tracking: "${tracking}",
             overlay: "${overlay}", verification: "${verification}", track_every: 1,
             unet_checkpoint: unet_seg_held.pt}  # U-Net fine-tuned with grey bricks + held brick (docs/pixels.md)
  execute: {uses: sim, in: {plan: plan.plan, policy: policy.policy, pick: pick.pick,
                            perception: perception.perception}}
