# Record scripted-expert demonstrations (issue 6 item 1) into an episode store (docs/data.md).
#   brickcraft run recipes/collect_demos.yaml                                   # 3 x 230 episodes, 2 processes
#   brickcraft run recipes/collect_demos.yaml episodes_per_skill=8 out=outputs/demos_small workers=1
# Resumable: run the same command again after a kill; finished episodes (npz + index line) are skipped.
defaults:
  - collect: demos
  - _self_
name: collect_demos
seed: 0
executor: process
workers: 2
out: outputs/demos
episodes_per_skill: 230
image_size: 96

pipeline:
  plan:
    uses: collect
    config: {out: "${out}", episodes_per_skill: "${episodes_per_skill}", image_size: "${image_size}", seed: "${seed}"}
  record:
    map: {over: plan.jobs, item: job}
    body:
      demo: {stage: collect.episode, in: {job: job}}
    out: {entries: demo.entry}
  summary: {stage: collect.summary, in: {entries: record.entries, store: plan.store}}
