# Assembly by disassembly with the general skill set: every relative placement that interlocks or abuts.
_stage_: reasoning.dfs
skills: general
connectivity: true
observability: true
operability: true
stability: true
visible_fraction: 0.25
ray_grid: 3
camera_eye_m: [0.0, -0.45, 0.25]     # relative to the structure's base centre: from -y, 0.45 m away, 0.25 m up
camera_target_m: [0.0, 0.0, 0.03]
camera_anchor: structure
grasp_axis: y                         # the preferred closing axis of the fingers
grasp_choice: any                     # any: every grasp the gripper can make (issue 17); fixed: only grasp_axis
max_opening_m: 0.071                  # widest pad gap (panda_long)
min_clearance_m: 0.003                # least free gap per side when the fingers open over a brick
finger_thickness_m: 0.008
finger_width_m: 0.016
finger_depth_m: 0.012
clearance_m: 0.08
hand: true                            # the hand (palm) in the operability swept volume; sizes: the sim's panda_long
hand_half_along_m: 0.106
hand_half_across_m: 0.036
hand_above_grasp_m: 0.075
grasp_below_top_m: 0.0056
duplo_clutch_n: 1.0                   # clutch capacity per Duplo stud, N (docs/reasoning.md)
system_clutch_n: 0.98                 # StableLego's T = 100 gf per stud
bend_k: 5.0                           # per-joint bending allowance, clutch * pitch units
max_states: 50000                     # search budget: sub-states expanded
max_seconds: 60.0                     # search budget: wall clock
write_files: true
pictures: false
