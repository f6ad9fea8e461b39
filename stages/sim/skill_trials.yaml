# Single-step skill trials: every case x placements seeded placements, target already held.
_stage_: sim.skill_trials
robot: panda_long  # or panda (stock fingers)
image_size: 96
renderer: tiny
visual_detail: low  # low: decimated robot meshes (fast); full: stock meshes
randomize: true
retries: 0
max_cycles: 200
engage_force_n: 6.0
clutch_per_stud_n: 3.0
capture_xy_mm: 3.0
capture_yaw_deg: 5.0
grasp_force_n: 40.0
placements: 5
