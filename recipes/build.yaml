# Build any design file with the castle's pipeline (issue 17): plan (the reach skill set, grasp-aware) -> first
# brick by hand -> per step: pick from the pick area by pixels -> ground -> the assembly skill -> visual
# post-condition -> retries. Reads our YAML designs, LDraw, BrickGPT, StableLego and WorkBenchMark task files.
#   brickcraft run recipes/build.yaml design=designs/tiers/tier3/t3_s2026_000.yaml
#   brickcraft run recipes/build.yaml design=designs/workbench/example_task.yaml policy=scripted
#   brickcraft run recipes/build.yaml design=PATH reasoning=general seed=3
defaults:
  - castle
  - override reasoning: reach
  - _self_

name: build
design: ???
