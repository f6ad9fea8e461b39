# Mask tracking (sam2, optional): SAM 2's image predictor prompted with a box around each previous mask.
# Needs the sam2 package (pip install 'git+https://github.com/facebookresearch/sam2.git') and local weights;
# without them validation stops with one message naming what is missing. Not a dependency of BrickCraft.
_stage_: tracking.sam2
checkpoint: ""            # SAM 2 weights; "" = brickcraft/perception/weights/sam2.1_hiera_tiny.pt (not committed)
model_cfg: configs/sam2.1/sam2.1_hiera_t.yaml   # the config matching the weights (inside the sam2 package)
device: cpu
segmenter: unet           # first frame and re-seeding (the pipeline uses its segmentation option instead)
segmenter_checkpoint: ""
max_jump_px: 12.0         # box prompt = previous mask's box grown by this
min_area_px: 3
reseed_every: 5
clip_ref_to_structure: true
