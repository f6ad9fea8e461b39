# The paper's long-horizon protocol: pyramid, stairs, house, castle x 6 randomized trials; completion rate
# (largest count of correctly assembled bricks / total) mean +- std per structure.
# The assembly policy comes from the `policy` group (the pick stays the pose-based skill), the manual from `overlay`:
#   brickcraft run recipes/eval_long_horizon.yaml                                           # scripted expert
#   brickcraft run recipes/eval_long_horizon.yaml policy=diffusion policy.checkpoint=PATH   # BrickCraft
#   brickcraft run recipes/eval_long_horizon.yaml policy=gi_dp policy.checkpoint=PATH       # GI-DP baseline
# metrics.json: completion_rate, completion_rate/<design>, completion_rate_std/<design>, retries, failures/<class>;
# completion/completion_report.md and completion/completion.png, titled with the policy.
defaults:
  - policy: scripted
  - overlay: dim
  - _self_
name: eval_long_horizon
seed: 0            # episode seeds 0..trials-1 per design
executor: process
workers: 2
trials: 6
pipeline:
  policy: {stage: eval.policy_spec, config: {policy: "${policy}", overlay: "${overlay._stage_}"}}
  cases:
    stage: sim.episode_cases
    config:
      designs: [designs/pyramid.yaml, designs/stairs.yaml, designs/house.yaml, designs/castle.yaml]
      seeds: "${trials}"
  episodes:
    map: {over: cases.specs, item: spec}
    in: {policy: policy.spec}
    body: {episode: {stage: eval.episode, in: {spec: spec, policy: policy}}}
    out: {episodes: episode.episode}
  completion: {stage: eval.completion_metrics, in: {episodes: episodes.episodes, label: policy.label}}
