# Masks from the simulator's segmentation buffer (upper bound; needs the ids input).
_stage_: segmentation.oracle
