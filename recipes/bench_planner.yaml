# Planner benchmark (timings, not a test): brickcraft run recipes/bench_planner.yaml
# Median plan time for pyramid / stairs / house / castle (paper T) and random stable structures (general T),
# stability-LP time against structure size, and the `brickcraft plan designs/castle.yaml --out DIR` command
# against the same command on a one-brick design (subprocesses, interleaved; target: at most 0.5 s more).
# Writes bench_planner.md; medians go to metrics.json.
name: bench_planner
seed: 0

pipeline:
  bench: {stage: bench.planner, config: {sizes: [25, 50, 100, 200], stability_sizes: [10, 20, 50, 100, 200], repeats: 3, seed: 0, plan_cli_repeats: 7}}
