# The closed loop as nodes (recipes/castle.yaml): opens a seeded trial world and the episode; the steps, attempts
# and control cycles are the recipe's loop nodes. Same keys as execute_plan.yaml (the whole loop in one node).
defaults:
  - execute_plan
  - _self_
_stage_: execution.episode
