# Issue 15's single-step protocol with every control in one run: the method (BrickCraft: tau + situated manual)
# and each control play the very same 240 trials (3 skills x 16 structures x 5 placements, staging start), and
# controls_report.md / controls.png put them side by side with standard errors and the paired difference:
#   brickcraft run recipes/eval_controls.yaml                                  # all controls, committed checkpoints
#   brickcraft run recipes/eval_controls.yaml checkpoint=PATH gi_dp_checkpoint=PATH2
#   brickcraft run recipes/eval_controls.yaml "controls=[brickcraft,null]" placements=1   # a quick subset
# controls (the method first): brickcraft, wrong_tau (each trial gets another skill's tau), blank_manual (the
# manual replaced by a uniform image), gi_dp (goal image, no tau, raw frame), servo (pixel geometry: M_ref + depth
# + calibration + tau, scripted waypoints), null (straight descent with the learned skill's rules), scripted (the
# privileged demonstrator: an upper bound, never a headline).
defaults:
  - policy@policies.brickcraft: diffusion
  - policy@policies.wrong_tau: diffusion
  - policy@policies.blank_manual: diffusion
  - policy@policies.gi_dp: gi_dp
  - policy@policies.servo: servo
  - policy@policies.null: "null"
  - policy@policies.scripted: scripted
  - overlay: dim
  - _self_
name: eval_controls
seed: 1            # trial seeds 1000*seed + 17*i + k, as eval_skills.yaml
executor: process
workers: 2
placements: 5
start: staging
checkpoint: brickcraft/skills/weights/policy_small_dim.pt
gi_dp_checkpoint: brickcraft/skills/weights/policy_small_gi_dp.pt
controls: [brickcraft, wrong_tau, blank_manual, gi_dp, servo, "null", scripted]
# the staging-start design (the network drives the whole skill from the staging pose); the policy=diffusion default
# is the look design, recipes/eval_controls_look.yaml
preset: small
gi_dp_preset: gi_dp
policies:
  brickcraft: {checkpoint: "${checkpoint}", preset: "${preset}", approach: staging}
  wrong_tau: {checkpoint: "${checkpoint}", preset: "${preset}", approach: staging, ablations: [wrong_tau]}
  blank_manual: {checkpoint: "${checkpoint}", preset: "${preset}", approach: staging, ablations: [blank_manual]}
  gi_dp: {checkpoint: "${gi_dp_checkpoint}", preset: "${gi_dp_preset}", approach: staging}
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
