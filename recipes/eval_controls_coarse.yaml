# Issue 15's single-step protocol for the learned skill behind the coarse approach (skills/approach.py): every trial
# starts at a staging pose; the servo's pixel estimate (not learned, not privileged) carries the brick to a hover
# above it, and the policy takes over there. The method and each control play the very same 240 trials
# (3 skills x 16 structures x 5 placements) in one run; controls_report.md / controls.png put them side by side:
#   brickcraft run recipes/eval_controls_coarse.yaml
#   brickcraft run recipes/eval_controls_coarse.yaml "controls=[brickcraft,null_coarse]" placements=1   # quick
# controls: null_coarse (straight down from the hover: what the coarse estimate alone places), wrong_tau and
# blank_manual (the method's checkpoint with another skill's tau / a uniform manual, after the same approach), gi_dp
# (goal image, no tau, trained on the same hover demonstrations, after the same approach), servo (the whole target
# from pixels, snapped, scripted waypoints), servo_wrist (the servo refined by a scripted close look of the wrist
# camera), null (straight down from the staging pose), scripted (the privileged demonstrator: an upper bound).
defaults:
  - policy@policies.brickcraft: diffusion
  - policy@policies.wrong_tau: diffusion
  - policy@policies.blank_manual: diffusion
  - policy@policies.gi_dp: gi_dp
  - policy@policies.null_coarse: "null"
  - policy@policies.servo: servo
  - policy@policies.servo_wrist: servo_wrist
  - policy@policies.null: "null"
  - policy@policies.scripted: scripted
  - overlay: dim
  - _self_
name: eval_controls_coarse
seed: 1            # trial seeds 1000*seed + 17*i + k, as eval_controls.yaml: the very same 240 trials
executor: process
workers: 2
placements: 5
start: staging
checkpoint: brickcraft/skills/weights/policy_small_dim_coarse.pt
gi_dp_checkpoint: brickcraft/skills/weights/policy_small_gi_dp_coarse.pt
controls: [brickcraft, wrong_tau, blank_manual, gi_dp, null_coarse, servo, servo_wrist, "null", scripted]
preset: small_wrist_zoom          # the method's network: small + the fixed window of the 2x hand camera
gi_dp_preset: gi_dp_wrist_zoom    # GI-DP with the same hand window (no tau, no manual)
policies:
  brickcraft: {checkpoint: "${checkpoint}", preset: "${preset}", approach: coarse}
  wrong_tau: {checkpoint: "${checkpoint}", preset: "${preset}", approach: coarse, ablations: [wrong_tau]}
  blank_manual: {checkpoint: "${checkpoint}", preset: "${preset}", approach: coarse, ablations: [blank_manual]}
  gi_dp: {checkpoint: "${gi_dp_checkpoint}", preset: "${gi_dp_preset}", approach: coarse}
  null_coarse: {approach: coarse}
pipeline:
  policy: {stage: eval.policy_specs, config: {policies: "${policies}", select: "${controls}", overlay: "${overlay._stage_}"}}
  cases: {stage: sim.skill_cases, config: {cases_dir: designs/eval, placements: "${placements}", start: "${start}"}}
  runs:
    map: {over: policy.specs, item: spec_policy, executor: serial}
    in: {specs: cases.specs}
    body:
      trials:
        map: {over: specs, item: spec, executor: "${executor}", workers: "${workers}"}
        in: {policy: spec_policy}
        body: {trial: {stage: eval.skill_trial, in: {spec: spec, policy: policy}}}
        out: {results: trial.result}
    out: {results: trials.results}
  compare: {stage: eval.compare_controls, in: {results: runs.results, labels: policy.labels}}
