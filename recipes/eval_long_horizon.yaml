# The paper's long-horizon protocol: pyramid, stairs, house, castle x 6 randomized trials; completion rate
# (largest count of correctly assembled bricks / total) mean +- std per structure.
#   brickcraft run recipes/eval_long_horizon.yaml
# metrics.json: completion_rate, completion_rate/<design>, completion_rate_std/<design>, retries, failures/<class>;
# completion/completion_report.md and completion/completion.png.
name: eval_long_horizon
seed: 0            # episode seeds 0..trials-1 per design
executor: process
workers: 2
trials: 6
pipeline:
  cases:
    stage: sim.episode_cases
    config:
      designs: [designs/pyramid.yaml, designs/stairs.yaml, designs/house.yaml, designs/castle.yaml]
      seeds: "${trials}"
  episodes:
    map: {over: cases.specs, item: spec}
    body: {episode: {stage: sim.episode, in: {spec: spec}}}
    out: {episodes: episode.episode}
  completion: {stage: eval.completion_metrics, in: {episodes: episodes.episodes}}
