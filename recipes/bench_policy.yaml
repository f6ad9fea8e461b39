# Learned-policy inference latency (issue 6: <= 50 ms per action chunk on CPU; a benchmark, not a test):
#   brickcraft run recipes/bench_policy.yaml
#   brickcraft run recipes/bench_policy.yaml checkpoint=outputs/full/train_gi_dp/policy.pt
# One torch thread; samples=1 (one denoised chunk) and samples=4 (the closed-loop default: 4 chunks in one
# batched call, per-step median) measured interleaved; denoise_steps=[0,5] also times 5 DDIM steps; trace=[true,false]
# times the frozen TorchScript U-Net the closed loop runs (policy.sampler.trace, default) beside the eager module.
# metrics.json: policy/infer_ms_median/samples_<k> (and .../samples_<k>/steps_<n> for each nonzero entry, and
# .../eager for the eager module).
name: bench_policy
seed: 0
checkpoint: brickcraft/skills/weights/policy_small_look_abs3.pt   # the policy=diffusion default
denoise_steps: [0]     # DDIM steps per chunk, each timed with every samples count (0 = the checkpoint's, 10)
trace: [true, false]   # U-Net modes: the frozen trace (what the closed loop runs) and the eager module

pipeline:
  latency: {stage: bench.policy, config: {checkpoint: "${checkpoint}", samples: [1, 4], denoise_steps: "${denoise_steps}", trace: "${trace}", iters: 30, threads: 1}}
