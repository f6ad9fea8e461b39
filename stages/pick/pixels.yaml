# Pick from pixels (issue 16): the step's brick by type and colour among the pick area's scattered bricks, from the
# pick-area camera (survey) and the wrist camera (close look); a grasp whose fingers clear the neighbours. Not
# privileged. Needs a pick area (sim.pick_area: scatter or a layout file).
_stage_: pick.pixels
look_height_m: 0.10       # hand above the brick's top for the close look (wrist camera at 2x: ~1.5 mm/px)
transit_height_m: 0.25    # least travel height to the area (clear of the structure)
finger_clearance_m: 0.008 # pads pre-open to the brick's width + this per side
margin_m: 0.003           # growth of the pads' swept boxes in the clearance check
attempts: 2               # grasps, each after a fresh survey
candidates: 3             # bricks looked at closely per attempt
match_radius_m: 0.035     # the close look's brick within this of the survey's estimate
held_fraction: 0.4        # post-condition: share of the held brick's pixels the wrist view must show
approach_height_m: 0.07
lift_height_m: 0.14
grasp_z_offset_m: 0.004
speed_mps: 0.3
descend_speed_mps: 0.1
close_cycles: 6
width_tol_m: 0.004
min_lift_m: 0.03
reach_min_m: 0.25
reach_max_m: 0.8
upright_tol_deg: 10.0
park_m: [0.42, 0.22, 0.22]   # the hand waits here after a pick: behind the structure, above the workspace view
