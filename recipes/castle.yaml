# Build the castle (11 bricks) with the robot: plan -> first brick by hand -> per plan step: pick -> ground ->
# control cycles -> post-condition -> retry or next.
#   brickcraft run recipes/castle.yaml                       # one seeded trial (placement, camera, light)
#   brickcraft run recipes/castle.yaml seed=3 policy=scripted   # the scripted expert instead of the learned skill
#   brickcraft run recipes/castle.yaml pick=oracle             # the pick's privileged upper bound (simulator poses)
#   brickcraft run recipes/castle.yaml pick=pose sim.pick_area=none   # the old feeder + pose pick
#   brickcraft run recipes/castle.yaml -m seed=0,1,2,3,4,5   # six trials, one run folder each
# Execution by pixels (docs/pixels.md): each step is grounded in the workspace image (U-Net segmentation, ECC
# alignment), tracked every control cycle (situated manual in run.rrd, sheets/step_XX.png per step) and checked
# by the visual post-condition, which decides the retries. Each phase is a registered stage that the loop calls
# through its ports (docs/engine.md "Phases"); swap any part for any stage whose ports fit, also a plugin's:
#   brickcraft run recipes/castle.yaml segmentation=oracle tracking=oracle verification=oracle  # simulator state
#   brickcraft run recipes/castle.yaml segmentation=color tracking=reseg overlay=bbox
#   brickcraft run recipes/castle.yaml segmentation=mine   # stages/segmentation/mine.yaml: _stage_: mypkg.seg
# The loop itself is nodes (figure: docs/figures/castle_graph.png): `steps` runs once per plan step, `attempts`
# until the step is verified or its retries are used up, `cycles` every control cycle until the skill is done.
# They carry the live episode (world, privilege log, results so far): a handle, so none of them is cached.
# recipes/castle_opaque.yaml runs the same loop inside one node (sim.execute_plan): same seed, same results.
# pyramid.yaml, stairs.yaml and house.yaml reuse this recipe with another design.
defaults:
  - reasoning: paper
  - policy: diffusion   # the committed learned skill (docs/learned.md); policy=scripted: the expert
  - pick: pixels        # from the pick area by pixels (docs/pick.md); pick=oracle: its privileged upper bound
  - sim: episode        # world, trial and runner keys (stages/sim/execute_plan.yaml): sim.retries=1, ...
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
  pick_area: scatter    # the plan's bricks + 3 spares scattered in the pick area; pick=pose needs sim.pick_area=none

pipeline:
  load: {stage: design.load, config: {path: "${design}"}}
  plan: {uses: reasoning, in: {structure: load.structure}}
  policy: {uses: policy}
  pick: {uses: pick}
  perception:  # the phases the loop's ground / track / verify nodes call (validated against their ports)
    stage: perception.pipeline
    config: {segmentation: "${segmentation}", alignment: "${alignment}", tracking: "${tracking}",
             overlay: "${overlay}", verification: "${verification}", track_every: 1,
             unet_checkpoint: unet_seg_held.pt}  # U-Net fine-tuned with grey bricks + held brick (docs/pixels.md)
  execute:  # a fresh seeded trial world, the first brick placed by hand; run.rrd, steps/, sheets/ in its folder
    uses: sim
    in: {plan: plan.plan, policy: policy.policy, pick: pick.pick, perception: perception.perception}
  steps:  # per plan step
    loop: {until: next.done, max_cycles: 1000}
    in: {episode: execute.episode}
    carry: {episode: next.episode}
    out: {episode: episode}
    body:
      begin: {stage: execution.step, in: {episode: episode}}
      attempts:  # until verified, a failure that is not retried, or 1 + sim.retries attempts
        loop: {until: verify.done, max_cycles: 100}
        in: {step: begin.step}
        carry: {step: verify.step}
        out: {step: step}
        body:
          pick: {stage: execution.pick, in: {step: step}}  # the pick (pixels by default; docs/pick.md)
          ground: {stage: execution.ground, in: {step: pick.step, held: pick.held}}  # render + segment + align
          cycles:  # per control cycle, until the skill is done or sim.max_cycles
            loop: {until: track.done, max_cycles: "${sim.max_cycles}"}
            in: {step: ground.step}
            carry: {step: track.step}
            out: {step: step}
            body:
              policy: {stage: execution.policy, in: {step: step}}  # reads obs + its situated manual
              act: {stage: execution.act, in: {step: policy.step, acted: policy.acted}}
              track: {stage: execution.track, in: {step: act.step, acted: policy.acted}}  # track + overlay
          verify: {stage: execution.verify, in: {step: cycles.step}}  # settle, ground truth, post-condition
      next: {stage: execution.next, in: {episode: episode, step: attempts.step}}
  report: {stage: execution.report, in: {episode: steps.episode}}  # closes the world; metrics.json
