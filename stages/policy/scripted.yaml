# Scripted assembly expert (simulator-state waypoints + min-jerk at 10 Hz).
_stage_: policy.scripted
clearance_m: 0.05
align_height_m: 0.006
touch_height_m: 0.001
press_depth_m: 0.0015
speed_mps: 0.3
align_speed_mps: 0.08
press_speed_mps: 0.01
press_hold: 3
release_hold: 2
press_force_n: 10.0  # force-guarded press: no lower once the wrist feels this
retreat_m: 0.06
noise_xy_mm: 0.0      # noise on the free-space waypoints (above, retreat)
noise_z_mm: 0.0
noise_yaw_deg: 0.0
align_noise_mm: 0.0   # noise on the aligned/press waypoints (keep < capture tolerance 3 mm)
