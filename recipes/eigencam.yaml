# EigenCAM heatmaps (issue 6 item 5): the workspace encoder of BrickCraft vs GI-DP on the same frames, side by
# side (first principal component of the encoder's last feature map). BrickCraft's encoder sees the situated
# manual of each frame, GI-DP's the raw frame.
#   brickcraft run recipes/eigencam.yaml brickcraft=BC.pt gi_dp=GIDP.pt                     # fresh scripted frames
#   brickcraft run recipes/eigencam.yaml brickcraft=BC.pt gi_dp=GIDP.pt store=outputs/demos # recorded frames
#   brickcraft run recipes/eigencam.yaml brickcraft=BC.pt gi_dp=GIDP.pt "others={bbox: BBOX.pt}" overlay=bbox
# Output: cam/eigencam.png (rows: frame, one per policy) and cam/eigencam.npz (raw, manual, heat_<label>).
defaults:
  - overlay: dim
  - _self_
name: eigencam
seed: 0            # fresh frames: the trial seed
brickcraft: ""
gi_dp: ""
others: {}
store: ""
episode: -1
case: ""
frames: 4
pipeline:
  cam:
    stage: eval.eigencam
    config: {brickcraft: "${brickcraft}", gi_dp: "${gi_dp}", others: "${others}", store: "${store}",
             episode: "${episode}", overlay: "${overlay._stage_}", frames: "${frames}", case: "${case}"}
