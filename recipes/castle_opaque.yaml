# castle.yaml with the whole closed loop in one node (sim.execute_plan: brickcraft.execution.episode.execute_plan),
# as before the loop became nodes; same seed, same results as castle.yaml (tests/execution/test_loop_nodes.py).
#   brickcraft run recipes/castle_opaque.yaml policy=scripted
defaults:
  - reasoning: paper
  - policy: diffusion   # the committed learned skill (docs/learned.md); policy=scripted: the expert
  - pick: pixels        # from the pick area by pixels, as castle.yaml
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
sim:
  pick_area: scatter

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
