# Long-horizon episode specs: designs (planned once each) x seeds.
_stage_: sim.episode_cases
designs: [designs/pyramid.yaml, designs/stairs.yaml, designs/house.yaml, designs/castle.yaml]
seeds: 6
robot: panda_long
image_size: 96
renderer: tiny
visual_detail: low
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
