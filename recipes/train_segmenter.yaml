# Train the perception U-Net on randomized scenes of the simulated world (labels from the segmentation buffer).
#   brickcraft run recipes/train_segmenter.yaml                      (checkpoint in the run folder)
#   brickcraft run recipes/train_segmenter.yaml out=brickcraft/perception/weights/unet_seg.pt   (replace the committed one)
# Then measure it on held-out scenes: brickcraft run recipes/bench_perception.yaml
name: train_segmenter
seed: 0
out: ""

pipeline:
  train:
    stage: segmentation.train_unet
    config:
      n_train: 1500
      n_val: 200
      size: 96
      channels: [16, 32, 64]
      epochs: 12
      batch: 32
      lr: 0.003
      class_weights: [0.5, 1.0, 1.0, 2.0]
      seed: ${seed}
      threads: 2
      out: ${out}
      init: ""
      held_prob: 0.75
      visual_detail: full
