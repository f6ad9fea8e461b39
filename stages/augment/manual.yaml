# Situated manuals for recorded episodes: render -> segment -> ECC align -> track -> overlay (brickcraft.data.augment).
_stage_: augment.episodes
store: outputs/demos
skill: ""                   # "" = all skills
split: ""
success_only: true
limit: 0                    # 0 = every episode
overwrite: false
overlay: dim                # dim (layer manual_dim) | bbox (layer manual_bbox, the ablation); the recipe takes it from the overlay group
segmenter: color            # color | unet | oracle (the recorded ground-truth masks); see docs/data.md
tracker: reseg              # reseg | flow
checkpoint: ""              # "" = the committed U-Net
floor: 0.25
ramp_px: 10.0
thickness: 1
