# The paper's long-horizon protocol: pyramid, stairs, house, castle x 6 randomized trials; completion rate
# (largest count of correctly assembled bricks / total) mean +- std per structure.
# The assembly policy comes from the `policy` group, the pick from `pick` (default: the feeder's pose pick, as the
# figures of issue 15 were measured; from the pick area: pick=pixels sim.pick_area=scatter), the manual from `overlay`:
#   brickcraft run recipes/eval_long_horizon.yaml                                           # scripted expert
#   brickcraft run recipes/eval_long_horizon.yaml policy=diffusion policy.checkpoint=PATH   # BrickCraft
#   brickcraft run recipes/eval_long_horizon.yaml policy=gi_dp policy.checkpoint=PATH       # GI-DP baseline
#   brickcraft run recipes/eval_long_horizon.yaml pick=pixels sim.pick_area=scatter        # pick from pixels (16)
# Pixels decide the retries: every episode runs the castle recipe's default perception (U-Net segmentation, ECC
# alignment, flow tracking, the visual post-condition); ground truth only judges it (metrics visual/*: false accept
# and false reject rates of the post-condition). Swap a phase as in castle.yaml (segmentation=color ...).
# metrics.json: completion_rate, completion_rate/<design>, completion_rate_std/<design>, retries, failures/<class>,
# visual/false_accept_rate, visual/false_reject_rate; completion/completion_report.md and completion/completion.png.
defaults:
  - policy: scripted
  - pick: pose        # the feeder's pose pick (privileged); pick=pixels sim.pick_area=scatter: from the pick area
  - segmentation: unet
  - alignment: ecc
  - tracking: flow
  - overlay: dim
  - verification: visual
  - _self_
name: eval_long_horizon
seed: 0            # episode seeds 0..trials-1 per design
sim:
  pick_area: none  # scatter: the plan's bricks + spares in the pick area (with pick=pixels or pick=oracle; issue 16)
executor: process
workers: 2
trials: 6
pipeline:
  policy: {stage: eval.policy_spec, config: {policy: "${policy}", overlay: "${overlay._stage_}"}}
  perception:  # the phases every episode grounds, tracks and verifies with (castle.yaml's)
    stage: perception.pipeline
    config: {segmentation: "${segmentation}", alignment: "${alignment}", tracking: "${tracking}",
             overlay: "${overlay}", verification: "${verification}", track_every: 1, sheets: false,
             unet_checkpoint: unet_seg_held.pt}
  pick: {uses: pick}
  cases:
    stage: sim.episode_cases
    in: {pick: pick.pick}
    config:
      designs: [designs/pyramid.yaml, designs/stairs.yaml, designs/house.yaml, designs/castle.yaml]
      seeds: "${trials}"
      pick_area: "${sim.pick_area}"
  episodes:
    map: {over: cases.specs, item: spec}
    in: {policy: policy.spec, perception: perception.perception}
    body: {episode: {stage: eval.episode, in: {spec: spec, policy: policy, perception: perception}}}
    out: {episodes: episode.episode}
  completion: {stage: eval.completion_metrics, in: {episodes: episodes.episodes, label: policy.label}}
