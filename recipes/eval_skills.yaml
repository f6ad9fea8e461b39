# The paper's single-step protocol: 3 skills x (8 seen + 8 unseen base structures) x 5 randomized placements =
# 240 trials, each starting with the target brick held at a staging pose drawn independently of the target
# (issue 15); trials run on the engine's process executor. recipes/eval_controls.yaml runs every control beside it.
# The policy comes from the `policy` group (stages/policy/), the situated-manual layer from `overlay`:
#   brickcraft run recipes/eval_skills.yaml                                           # scripted expert
#   brickcraft run recipes/eval_skills.yaml policy=diffusion policy.checkpoint=PATH   # BrickCraft
#   brickcraft run recipes/eval_skills.yaml policy=gi_dp policy.checkpoint=PATH       # GI-DP baseline
#   brickcraft run recipes/eval_skills.yaml policy=diffusion overlay=bbox policy.checkpoint=BBOX_PATH  # ablation
#   brickcraft run recipes/eval_skills.yaml "+pipeline.cases.config.skills=[stack]" executor=serial
#   brickcraft run recipes/eval_skills.yaml policy=null                          # the null control
#   brickcraft run recipes/eval_skills.yaml start=held                           # the old privileged start
# metrics.json: success_rate, success_rate/<skill>, success_rate/<skill>/<seen|unseen>, trials, failures/<class>;
# metrics/skill_report.md and metrics/skill_success.png (seen vs unseen bars per skill), titled with the policy.
defaults:
  - policy: scripted
  - overlay: dim
  - _self_
name: eval_skills
seed: 1            # trial seeds 1000*seed + 17*i + k (fixed when the specs are made; identical on every executor)
executor: process
workers: 2
placements: 5
start: staging     # staging: a staging pose drawn from the trial seed, independent of the target (no handover
                   # carry; metrics add start_to_target_xy_m/median|max); held: the brick above its target, the old
                   # protocol (privileged: 1, not comparable)
pipeline:
  policy: {stage: eval.policy_spec, config: {policy: "${policy}", overlay: "${overlay._stage_}"}}
  cases: {stage: sim.skill_cases, config: {cases_dir: designs/eval, placements: "${placements}", start: "${start}"}}
  trials:
    map: {over: cases.specs, item: spec}
    in: {policy: policy.spec}
    body: {trial: {stage: eval.skill_trial, in: {spec: spec, policy: policy}}}
    out: {results: trial.result}
  metrics: {stage: eval.skill_metrics, in: {results: trials.results, label: policy.label}}
