# The paper's single-step protocol: 3 skills x (8 seen + 8 unseen base structures) x 5 randomized placements =
# 240 trials, each starting with the target brick already held; trials run on the engine's process executor.
# The policy comes from the `policy` group (stages/policy/), the situated-manual layer from `overlay`:
#   brickcraft run recipes/eval_skills.yaml                                           # scripted expert
#   brickcraft run recipes/eval_skills.yaml policy=diffusion policy.checkpoint=PATH   # BrickCraft
#   brickcraft run recipes/eval_skills.yaml policy=gi_dp policy.checkpoint=PATH       # GI-DP baseline
#   brickcraft run recipes/eval_skills.yaml policy=diffusion overlay=bbox policy.checkpoint=BBOX_PATH  # ablation
#   brickcraft run recipes/eval_skills.yaml "+pipeline.cases.config.skills=[stack]" executor=serial
#   brickcraft run recipes/eval_skills.yaml policy=null start=staging            # issue #15's staging start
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
start: held        # held: the brick above its target (privileged: 1); staging: a staging pose drawn from the trial
                   # seed, independent of the target (no handover carry); metrics add start_to_target_xy_m/median|max
pipeline:
  policy: {stage: eval.policy_spec, config: {policy: "${policy}", overlay: "${overlay._stage_}"}}
  cases: {stage: sim.skill_cases, config: {cases_dir: designs/eval, placements: "${placements}", start: "${start}"}}
  trials:
    map: {over: cases.specs, item: spec}
    in: {policy: policy.spec}
    body: {trial: {stage: eval.skill_trial, in: {spec: spec, policy: policy}}}
    out: {results: trial.result}
  metrics: {stage: eval.skill_metrics, in: {results: trials.results, label: policy.label}}
