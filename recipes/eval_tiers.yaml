# The tier evaluation of issue 17: every design of designs/tiers (25 per tier, seed 2026) is planned (reasoning: the
# reach skill set, grasp-aware) and every planned design built once in a seeded trial world: bricks picked from the
# pick area by pixels, the assembly policy of the `policy` group, the castle recipe's pixel perception deciding the
# retries (the colour segmenter; the post-condition's depth check where the silhouette cannot see a stacked brick).
# Per tier: planning success, full-build success (every brick placed), completion and the visual check's false
# accept / false reject rates against ground truth.
#   brickcraft run recipes/eval_tiers.yaml                          # scripted assembly (privileged reference)
#   brickcraft run recipes/eval_tiers.yaml policy=diffusion         # the committed learned skill
#   brickcraft run recipes/eval_tiers.yaml executor=ray workers=4   # on Ray workers
#   brickcraft run recipes/eval_tiers.yaml "designs=[designs/tiers/tier1]" seeds=2
# metrics.json: planned/<tier>, full_build/<tier>, completion/<tier>, failures/<tier>/<class>, visual/<tier>/...,
# plan_median_ms;
# metrics/tier_report.md (with every unplanned design's reason) and metrics/tiers.png.
defaults:
  - policy: scripted
  - pick: pixels
  - segmentation: color   # classical HSV: on these shapes it beats the U-Net trained on the paper's rows (docs/tiers.md)
  - alignment: ecc
  - tracking: flow
  - overlay: dim
  - verification: visual
  - _self_
name: eval_tiers
seed: 0
executor: process
workers: 2
seeds: 1
designs: [designs/tiers/tier1, designs/tiers/tier2, designs/tiers/tier3, designs/tiers/tier4]
planner: {skills: reach}
pipeline:
  policy: {stage: eval.policy_spec, config: {policy: "${policy}", overlay: "${overlay._stage_}"}}
  perception:
    stage: perception.pipeline
    config: {segmentation: "${segmentation}", alignment: "${alignment}", tracking: "${tracking}",
             overlay: "${overlay}", verification: "${verification}", track_every: 1, sheets: false,
             unet_checkpoint: unet_seg_held.pt}
  pick: {uses: pick}
  cases:
    stage: eval.tier_cases
    in: {pick: pick.pick}
    config: {designs: "${designs}", seeds: "${seeds}", planner: "${planner}", pick_area: scatter}
  episodes:
    map: {over: cases.specs, item: spec, executor: "${executor}", workers: "${workers}"}
    in: {policy: policy.spec, perception: perception.perception}
    body: {episode: {stage: eval.episode, in: {spec: spec, policy: policy, perception: perception}}}
    out: {episodes: episode.episode}
  metrics: {stage: eval.tier_metrics, in: {designs: cases.designs, episodes: episodes.episodes, label: policy.label}}
