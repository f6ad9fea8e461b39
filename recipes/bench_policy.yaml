# Learned-policy inference latency (issue 6: <= 50 ms per action chunk on CPU; a benchmark, not a test):
#   brickcraft run recipes/bench_policy.yaml
#   brickcraft run recipes/bench_policy.yaml checkpoint=outputs/full/train_gi_dp/policy.pt
# One torch thread; samples=1 (one denoised chunk) and samples=4 (the closed-loop default: 4 chunks in one
# batched call, per-step median) measured interleaved. metrics.json: policy/infer_ms_median/samples_<k>.
name: bench_policy
seed: 0
checkpoint: brickcraft/skills/weights/policy_small_look_abs2.pt   # the policy=diffusion default

pipeline:
  latency: {stage: bench.policy, config: {checkpoint: "${checkpoint}", samples: [1, 4], iters: 30, threads: 1}}
