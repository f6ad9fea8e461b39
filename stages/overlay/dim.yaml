# The paper's situated manual: outside the masks brightness x 0.25, 10-px ramp from the mask boundary.
_stage_: overlay.dim
floor: 0.25
ramp_px: 10.0
