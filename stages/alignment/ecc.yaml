# ECC affine alignment of the rendered structure mask onto the observed one, coarse to fine.
_stage_: alignment.ecc
motion: affine
init: centroid
levels: 3
blur_sigma_px: 2.0
max_iters: 60
eps: 1.0e-5
gauss_filt_size: 5
ignore_dilate_px: 2
min_iou: 0.6
max_scale_dev: 0.15
min_mask_px: 4
clean_min_frac: 0.2
fallback_motions: [euclidean, translation]
