# Simulator speed: both cameras every cycle vs physics only vs rendering alone, stock vs light visual meshes.
#   brickcraft run recipes/bench_sim.yaml            (writes <run>/bench/bench_sim.md, bench_sim.json, metrics.json)
name: bench_sim
seed: 0
cache: false
pipeline:
  bench:
    stage: bench.sim
    config: {design: designs/pyramid.yaml, size: 96, repeats: 3, workers: [1, 2]}
