# Plan the assembly of a design: brickcraft run recipes/plan.yaml [design=designs/house.yaml] [reasoning=general]
# Writes plan.json, manual.ldr (0 STEP per step), steps/step_NN.png and stability.png under the plan node.
defaults:
  - reasoning: paper
  - _self_

name: plan
seed: 0
design: designs/castle.yaml

pipeline:
  load: {stage: design.load, config: {path: "${design}"}}
  plan: {uses: reasoning, in: {structure: load.structure}, config: {pictures: true}}
