# Scripted-expert demonstrations on the evaluation set's seen structures (brickcraft.data.collect).
_stage_: collect.demos
out: outputs/demos
eval_dir: designs/eval
split: seen
skills: [stack, stack_offset, beside]
episodes_per_skill: 230     # spread evenly over the 8 seen structures of each skill (the paper: 692 for three)
seed: 0
image_size: 96              # workspace and wrist cameras, pixels
randomize: true             # placement, camera jitter, light, distractors, feeder noise
max_cycles: 200
noise_xy_mm: 2.0            # expert waypoint noise (free-space waypoints); larger values lose the brick (docs/data.md)
noise_z_mm: 0.0
noise_yaw_deg: 2.0
align_noise_mm: 0.3         # on the aligned/press waypoints (keep < the 3 mm capture tolerance)
masks: true                 # ground-truth masks from the segmentation buffer
dart_xy_mm: 0.0             # DART recovery data: executed x/y perturbation during the descent, label unperturbed
start: look                 # look: staging, then the look approach from pixels; only the expert's part recorded
                            # (the committed skill's demonstrations); staging: a pose drawn from the seed,
                            # independent of the target (issue #15); held: above it; hover: above it within the
                            # coarse estimate's error (privileged; skills/approach.py); coarse: staging, then the
                            # coarse approach from pixels; only the expert's part recorded
zoom: 2                     # also record zoom_rgb (0 = none): look: the hand camera's window at 2x; workspace: a
                            # 3x crop of the workspace camera around the reference
zoom_source: look           # look: the window kept at the look pose | workspace: that crop | wrist: the fixed
                            # window of the 2x hand camera beyond the held brick
takeover_checkpoint: ""     # DAgger-style takeover (start look only; data/takeover.py): this checkpoint drives the
                            # fine phase first, for 0..takeover_max_cycles cycles (seeded), then the expert
                            # recovers from that state; only the expert's cycles are recorded
takeover_preset: small_look_target_abs
takeover_max_cycles: 40
recover_clearance_m: 0.015  # the expert's recovery lift: the held brick's bottom this far above the structure's top
