# Single-step trial specs: evaluation cases x placements (each spec carries its world/trial config).
_stage_: sim.skill_cases
cases_dir: designs/eval
skills: []        # e.g. [stack, beside]; empty: all three
splits: []        # [seen] or [unseen]; empty: both
placements: 5
start: held       # held: brick above the target (privileged setup); staging: issue #15's staging pose (seeded)
robot: panda_long
image_size: 96
renderer: tiny
visual_detail: low
randomize: true
retries: 0
max_cycles: 200
engage_force_n: 6.0
clutch_per_stud_n: 3.0
capture_xy_mm: 3.0
capture_yaw_deg: 5.0
grasp_force_n: 40.0
