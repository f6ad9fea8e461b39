# Long-horizon execution in a seeded trial world (placement, camera, light, distractors from ctx.seed).
_stage_: sim.execute_plan
robot: panda_long  # or panda (stock fingers)
image_size: 96
renderer: tiny
visual_detail: low  # low: decimated robot meshes (fast); full: stock meshes
randomize: true
retries: 2
max_cycles: 200
engage_force_n: 6.0
clutch_per_stud_n: 3.0
capture_xy_mm: 3.0
capture_yaw_deg: 5.0
grasp_force_n: 40.0
pick_area: none    # none: the feeder; scatter: the plan's bricks + spares laid out in the pick area (issue 16); or a layout file
pick_spares: 3
record: true        # run.rrd (both cameras every image_every cycles, bricks, actions, wrist force)
image_every: 5
step_pictures: true # steps/step_XX.png
