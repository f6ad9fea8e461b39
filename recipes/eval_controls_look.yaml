# Issue 15's single-step protocol for the learned skill behind the look approach (skills/look.py): every trial starts
# at a staging pose; the servo's pixel estimate (not learned, not privileged) carries the brick to the wrist servo's
# look pose, the hand camera's window there is kept, and the policy takes over, in the look frame. The method and
# each control play the very same 240 trials (3 skills x 16 structures x 5 placements) in one run:
#   brickcraft run recipes/eval_controls_look.yaml
#   brickcraft run recipes/eval_controls_look.yaml "controls=[brickcraft,blank_look]" placements=1   # quick
# controls: wrong_tau, blank_manual and blank_look (the method's checkpoint with another skill's tau / a uniform
# manual / a uniform look window, after the same approach), gi_dp (goal image, no tau, the same look window and
# demonstrations), null_coarse (straight down from the coarse approach's hover above the same estimate), servo (the
# estimate snapped, scripted waypoints), servo_wrist (the same look, read by scripted geometry instead of a network),
# null (straight down from the staging pose), scripted (the privileged demonstrator: an upper bound).
defaults:
  - policy@policies.brickcraft: diffusion
  - policy@policies.wrong_tau: diffusion
  - policy@policies.blank_manual: diffusion
  - policy@policies.blank_look: diffusion
  - policy@policies.gi_dp: gi_dp
  - policy@policies.null_coarse: "null"
  - policy@policies.servo: servo
  - policy@policies.servo_wrist: servo_wrist
  - policy@policies.null: "null"
  - policy@policies.scripted: scripted
  - overlay: dim
  - _self_
name: eval_controls_look
seed: 1            # trial seeds 1000*seed + 17*i + k, as eval_controls.yaml: the very same 240 trials
executor: process
workers: 2
placements: 5
start: staging
# the committed look design (the policy=diffusion / policy=gi_dp defaults; README: the fourteenth round made them, the
# night of 2026-12-25 retrained the head of the first: policy_small_look_abs3.pt)
checkpoint: brickcraft/skills/weights/policy_small_look_abs3.pt
gi_dp_checkpoint: brickcraft/skills/weights/policy_small_gi_dp_look2.pt
controls: [brickcraft, wrong_tau, blank_manual, blank_look, gi_dp, null_coarse, servo, servo_wrist, "null", scripted]
preset: small_look_target_abs     # the method's network (small_look: small + the hand camera's window from the look pose;
                                  # small_look_top: the same window as a world-aligned top view;
                                  # small_look_target: that view with the target head, the policy in the target frame;
                                  # small_look_target_abs: z in that frame too, absolute positions there)
gi_dp_preset: gi_dp_look          # GI-DP with the same look window (no tau, no manual)
policies:
  brickcraft: {checkpoint: "${checkpoint}", preset: "${preset}", approach: look}
  wrong_tau: {checkpoint: "${checkpoint}", preset: "${preset}", approach: look, ablations: [wrong_tau]}
  blank_manual: {checkpoint: "${checkpoint}", preset: "${preset}", approach: look, ablations: [blank_manual]}
  blank_look: {checkpoint: "${checkpoint}", preset: "${preset}", approach: look, ablations: [blank_look]}
  gi_dp: {checkpoint: "${gi_dp_checkpoint}", preset: "${gi_dp_preset}", approach: look}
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
