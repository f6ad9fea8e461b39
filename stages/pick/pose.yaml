# Pose-based pick: simulator pose + Gaussian noise (the 6D pose estimation stand-in).
_stage_: pick.pose
pose_noise_xy_mm: 0.5
pose_noise_yaw_deg: 1.0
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
