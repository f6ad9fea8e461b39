# Train a diffusion policy on an episode store (brickcraft.data.train, docs/learned.md).
_stage_: train.diffusion
preset: small          # small | resnet18 (BrickCraft) | gi_dp | gi_dp_resnet18 (recipes/train.yaml: from policy=)
policy: {}             # nested overrides of the preset, e.g. {unet: {down_dims: [64, 128, 256]}}
overlay: dim           # BrickCraft trains on the manual_<overlay> layer (dim | bbox)
goal: mix              # GI-DP goal images: mix (rendered even / real odd episodes) | rendered | real
skills: []             # [] = all skills in the store
per_skill: 0           # at most this many demonstrations per skill, evenly spaced (data-scaling rows); 0 = all
split: seen
extra_stores: []       # more stores whose episodes join the training set (e.g. takeover demonstrations)
max_ref_offset_m: null # look presets: leave out demos whose reference is farther (x or y) than this from the look's
                       # centre (null: 0.048, the top view's half width; off for other presets); 0 = keep all
steps: 20000
batch_size: 64
lr: 0.0001
warmup_steps: 500
grad_clip: 1.0
checkpoint_every: 1000 # checkpoints/latest.pt (resume point)
plot_every: 1000       # loss_curve.png
num_threads: 1         # torch threads (1 on the shared 2-core machine)
resume: true           # continue from <out>/checkpoints/latest.pt when present
rollouts: 0            # small closed-loop rollouts (this many single-step trials) at each checkpoint + the end; 0 = off
rollout_split: seen    # seen | unseen structures for those trials
rollout_eval_dir: designs/eval
rollout_max_cycles: 200
out: ""                # training folder ("" = the node's run folder)
