# Visual post-condition (mode: post) or pre-condition (mode: pre) from aligned mask IoUs.
_stage_: verification.visual
mode: post
pre_iou: 0.75
post_iou: 0.75
added_iou: 0.7
ignore_dilate_px: 2
before_margin_px: 1
cover_min: 0.6
extra_max_frac: 0.5
extra_margin_px: 2
min_brick_px: 8
pre_iou_boundary: 1.0   # pre threshold = min(pre_iou, 1 - 1.0 * boundary_px / area_px) of the expected structure
pre_iou_floor: 0.55
post_rank: true         # post: the designed pose must fit at least as well as x+-1, y+-1, x+-2, missing (- margin)
post_rank_margin: 0.02
post_rank_window_px: 2
post_rank_score: corr   # corr (blurred-mask correlation) or iou
post_rank_blur_px: 1.0
post_warp: either        # post: the step's warp, a fresh alignment of the after-state, or either (docs/pixels.md)
post_depth: fallback     # post: off | fallback (where the silhouette cannot see the added brick: is there a surface
                         # at the target top height where the design puts one? perception/depth_check.py)
depth_fallback_frac: 0.5 # fallback when the added brick's pixels outside the before-structure < this of its pixels
depth_min_frac: 0.5      # the depth check accepts when this fraction of the top surface the design adds is seen
depth_overturn_max_frac: 0.5  # depth overturns "y+-1 fits better" only when at most this share of the pixels where
                         # their depths differ is nearer y+-1 (0.5: any depth verdict for the design)
