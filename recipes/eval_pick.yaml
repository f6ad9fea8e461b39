# The pick evaluation of issue 16: seeded pick trials from randomized pick areas (5-10 scattered 2x2 / 2x4 bricks in
# eight colours, the light of the trial ranges, the pick-area camera jittered 5 mm / 2 deg), each asking for one brick
# by type and colour. The pixel pick, its privileged oracle and two controls (survey_only: no close look; null: a random
# brick whatever is asked) play the same seeds; ground truth judges.
#   brickcraft run recipes/eval_pick.yaml                     # 200 trials per mode (about 5 min on 2 cores)
#   brickcraft run recipes/eval_pick.yaml trials=20 executor=serial
#   brickcraft run recipes/eval_pick.yaml pick.finger_clearance_m=0.006
# metrics.json: pixels/<name> and oracle/<name>: identification_rate, pos_err_mm/median|p95, yaw_err_deg/median|p95,
# grasp_success_rate, postcondition_agreement, localize_ms/median|p95 (detection compute, one core), failures/<class>;
# metrics/pick_report.md (both modes beside the targets) and metrics/pick_errors.png (error histograms).
defaults:
  - pick: pixels
  - _self_
name: eval_pick
seed: 0            # trial seeds 1000*seed + i
executor: process
workers: 2
trials: 200
pipeline:
  pixels_cfg: {uses: pick}
  oracle_cfg: {stage: pick.oracle}
  cases: {stage: eval.pick_cases, config: {trials: "${trials}"}}
  pixels:
    map: {over: cases.specs, item: spec, executor: "${executor}", workers: "${workers}"}
    in: {pick: pixels_cfg.pick}
    body: {trial: {stage: eval.pick_trial, in: {spec: spec, pick: pick}}}
    out: {results: trial.result}
  oracle:
    map: {over: cases.specs, item: spec, executor: "${executor}", workers: "${workers}"}
    in: {pick: oracle_cfg.pick}
    body: {trial: {stage: eval.pick_trial, in: {spec: spec, pick: pick}}}
    out: {results: trial.result}
  survey_only:  # ablation: no close look (the grasp planned on the pick-area camera alone)
    map: {over: cases.specs, item: spec, executor: "${executor}", workers: "${workers}"}
    in: {pick: pixels_cfg.pick}
    body: {trial: {stage: eval.pick_trial, in: {spec: spec, pick: pick}, config: {variant: survey_only}}}
    out: {results: trial.result}
  "null":  # null control: a random upright brick, whatever is asked
    map: {over: cases.specs, item: spec, executor: "${executor}", workers: "${workers}"}
    in: {pick: pixels_cfg.pick}
    body: {trial: {stage: eval.pick_trial, in: {spec: spec, pick: pick}, config: {variant: "null"}}}
    out: {results: trial.result}
  metrics: {stage: eval.pick_metrics, in: {pixels: pixels.results, oracle: oracle.results,
                                           survey_only: survey_only.results, "null": "null.results"}}
