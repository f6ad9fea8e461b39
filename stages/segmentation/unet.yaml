# Small plain-torch U-Net; "" = the committed checkpoint brickcraft/perception/weights/unet_seg.pt.
_stage_: segmentation.unet
checkpoint: ""
threads: 1
fill_holes_px: 40   # fill background holes <= 40 px enclosed by the structure (missed brick-face pixels; 0: off)
