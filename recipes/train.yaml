# Train the learned assembly skill (issue 6 item 4) on an augmented demonstration store (docs/learned.md).
#   brickcraft run recipes/train.yaml store=outputs/demos steps=20000                    # BrickCraft, dim manual
#   brickcraft run recipes/train.yaml store=outputs/demos overlay=bbox                   # the bbox ablation
#   brickcraft run recipes/train.yaml store=outputs/demos policy=gi_dp                   # the GI-DP baseline
#   brickcraft run recipes/train.yaml store=outputs/demos out=outputs/train/bc_dim       # fixed folder: resumable
# policy= picks the preset (stages/policy/<policy>.yaml's `preset`), overlay= the manual layer (manual_<overlay>).
# Output: <out or run folder>/train/policy.pt, checkpoints/latest.pt, loss_curve.png. Cached on the store's digest +
# config + seed: re-running the same command reuses the trained checkpoint (cache=false retrains / resumes).
defaults:
  - policy: diffusion
  - overlay: dim
  - train: diffusion
  - _self_
name: train
seed: 0
store: outputs/demos
steps: 20000
batch_size: 64
out: ""

pipeline:
  data: {stage: data.store, config: {path: "${store}"}}
  train:
    uses: train
    config:
      preset: "${policy.preset}"
      overlay: "${overlay._stage_}"
      steps: "${steps}"
      batch_size: "${batch_size}"
      out: "${out}"
    in: {store: data.store}
