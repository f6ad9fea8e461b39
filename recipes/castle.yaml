# Build the castle (11 bricks) with the robot: plan -> first brick by hand -> per step: pick -> assembly skill ->
# post-condition -> next (retries on a failed post-condition).
#   brickcraft run recipes/castle.yaml                       # one seeded trial (placement, camera, light)
#   brickcraft run recipes/castle.yaml seed=3 policy=scripted
#   brickcraft run recipes/castle.yaml -m seed=0,1,2,3,4,5   # six trials, one run folder each
# pyramid.yaml, stairs.yaml and house.yaml reuse this recipe with another design.
defaults:
  - reasoning: paper
  - policy: scripted
  - pick: pose
  - sim: execute_plan
  - _self_

name: castle
seed: 0
design: designs/castle.yaml

pipeline:
  load: {stage: design.load, config: {path: "${design}"}}
  plan: {uses: reasoning, in: {structure: load.structure}}
  policy: {uses: policy}
  pick: {uses: pick}
  execute: {uses: sim, in: {plan: plan.plan, policy: policy.policy, pick: pick.pick}}
