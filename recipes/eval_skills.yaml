# The paper's single-step protocol: 3 skills x (8 seen + 8 unseen base structures) x 5 randomized placements =
# 240 trials, each starting with the target brick already held; trials run on the engine's process executor.
#   brickcraft run recipes/eval_skills.yaml                      # scripted expert
#   brickcraft run recipes/eval_skills.yaml "pipeline.cases.config.skills=[stack]" executor=serial
# metrics.json: success_rate, success_rate/<skill>, success_rate/<skill>/<seen|unseen>, trials, failures/<class>;
# metrics/skill_report.md and metrics/skill_success.png (seen vs unseen bars per skill).
name: eval_skills
seed: 1            # trial seeds 1000*seed + 17*i + k (fixed when the specs are made; identical on every executor)
executor: process
workers: 2
placements: 5
pipeline:
  cases: {stage: sim.skill_cases, config: {cases_dir: designs/eval, placements: "${placements}"}}
  trials:
    map: {over: cases.specs, item: spec}
    body: {trial: {stage: sim.skill_trial, in: {spec: spec}}}
    out: {results: trial.result}
  metrics: {stage: eval.skill_metrics, in: {results: trials.results}}
