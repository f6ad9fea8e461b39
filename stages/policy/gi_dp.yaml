# GI-DP baseline: the same diffusion policy without tau and situated manual, conditioned on the rendered goal
# image of the step.  brickcraft run recipes/castle.yaml policy=gi_dp policy.checkpoint=.../policy.pt
# Everything else (perception keys, sampler, signals, controller rules) is diffusion.yaml's.
defaults:
  - diffusion
  - _self_
_stage_: policy.gi_dp
checkpoint: brickcraft/skills/weights/policy_small_gi_dp_look2.pt  # committed (docs/learned.md); relative to cwd or
                      # repo root (policy_small_gi_dp.pt: the staging-start design, preset gi_dp, approach staging)
preset: gi_dp_look    # gi_dp_look (the look window) | gi_dp | gi_dp_resnet18 (no tau, no manual; rendered goal image)
