# Small plain-torch U-Net; "" = the committed checkpoint brickcraft/perception/weights/unet_seg.pt.
_stage_: segmentation.unet
checkpoint: ""
threads: 1
