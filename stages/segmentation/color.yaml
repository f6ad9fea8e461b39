# Classical HSV thresholds + morphology (OpenCV HSV: H 0..179, S/V 0..255).
_stage_: segmentation.color
brick_s_min: 120
brick_v_min: 60
exclude_hues: [64]      # the world's green baseplate (OpenCV hue)
exclude_hue_tol: 10
exclude_s_max: 190
sky_v_min: 254
grip_s_max: 40
grip_v_min: 110
on_plate_px: 3
grip_from_top: true
open_px: 1
close_px: 1
min_area_px: 6
target_max_area_frac: 0.6
target_radius_px: 6
