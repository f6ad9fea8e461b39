# Perception measurements (numbers for docs/perception.md; not a test):
#   brickcraft run recipes/bench_perception.yaml                 (U-Net segmenter, 200 trials each)
#   brickcraft run recipes/bench_perception.yaml segmenter=color n=50
# Latency of tracking + dim overlay per frame on one core; the engine's per-cycle overhead on those stages
# (through ports in a loop node, no cache, against the same stages called directly: docs/engine.md "Measured");
# U-Net per-class IoU on held-out scenes; grounding IoU / rate over randomized placements and camera jitter;
# verification false-accept / false-reject.
name: bench_perception
seed: 0
segmenter: unet
n: 200

pipeline:
  latency: {stage: bench.perception, config: {frames: 60, size: 96, repeats: 3}}
  loop_overhead: {stage: bench.engine_loop, config: {track: tracking.flow, overlay: overlay.dim, cycles: 300, repeats: 7}}
  segmentation: {stage: perception.evaluate, config: {what: segmentation, segmenter: "${segmenter}", n: "${n}", seed: 7}}
  alignment: {stage: perception.evaluate, config: {what: alignment, segmenter: "${segmenter}", n: "${n}", seed: 7}}
  verification: {stage: perception.evaluate, config: {what: verification, segmenter: "${segmenter}", n: "${n}", seed: 7}}
