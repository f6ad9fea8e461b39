#!/usr/bin/env bash
# Full-size learned-skill pipeline (docs/learned.md): collect -> augment -> train -> single-step + long-horizon eval.
# The recipes' defaults are the committed look design (look demonstrations, preset small_look_target_abs, the
# policy behind the look approach); recipes/eval_controls_look.yaml runs the method beside its controls.
#
#   scripts/train_all.sh                          # BrickCraft (dim manual), 230 demos/skill, ~60 min of training
#   VARIANTS="dim bbox gi_dp" scripts/train_all.sh # also the bbox ablation and the GI-DP baseline (60 min each)
#   EPISODES=8 STEPS=200 OUT=outputs/smoke scripts/train_all.sh   # a quick smoke run of the same script
#
# Every stage is resumable: re-running the script skips recorded/augmented episodes, reuses a trained checkpoint
# from the engine cache (same store + config + seed) or resumes training from <folder>/checkpoints/latest.pt.
# Environment knobs (defaults in brackets):
#   OUT [outputs/full]   EPISODES [230 per skill]   STEPS [7000; the committed checkpoint: 5000, 40 min on a core]
#   BATCH [64]   SEED [0]   EXECUTOR [process]   WORKERS [2]
#   TRAIN_ARGS ["train.lr=0.0003 train.warmup_steps=200"]   VARIANTS ["dim"]
#   TRIALS_PER_CASE [2]   TRIAL_LIMIT [0 = all]   LONG_SEEDS ["0 1 2 3 4 5"]   DESIGNS ["pyramid"]
set -euo pipefail
cd "$(dirname "$0")/.."
BC="${BC:-.venv/bin/brickcraft}"
PY="${PY:-.venv/bin/python}"
OUT="${OUT:-outputs/full}"
EPISODES="${EPISODES:-230}"
STEPS="${STEPS:-7000}"
BATCH="${BATCH:-64}"
SEED="${SEED:-0}"
EXECUTOR="${EXECUTOR:-process}"
WORKERS="${WORKERS:-2}"
VARIANTS="${VARIANTS:-dim}"
TRIALS_PER_CASE="${TRIALS_PER_CASE:-2}"
TRIAL_LIMIT="${TRIAL_LIMIT:-0}"
LONG_SEEDS="${LONG_SEEDS:-0 1 2 3 4 5}"
DESIGNS="${DESIGNS:-pyramid}"
TRAIN_ARGS="${TRAIN_ARGS-train.lr=0.0003 train.warmup_steps=200}"   # extra train.yaml overrides
STORE="$OUT/demos"
mkdir -p "$OUT"
log() { echo "[train_all $(date -u +%H:%M:%S)] $*" | tee -a "$OUT/train_all.log"; }

log "1/4 collect $EPISODES demos per skill -> $STORE"
"$BC" run recipes/collect_demos.yaml episodes_per_skill="$EPISODES" out="$STORE" executor="$EXECUTOR" \
  workers="$WORKERS" seed="$SEED"

for v in $VARIANTS; do
  ov="$v"; [ "$v" = "gi_dp" ] && ov="dim"   # GI-DP's rendered goal images come from the dim layer's render
  log "2/4 augment overlay=$ov"
  "$BC" run recipes/augment.yaml store="$STORE" overlay="$ov" executor="$EXECUTOR" workers="$WORKERS"
done

for v in $VARIANTS; do
  if [ "$v" = "gi_dp" ]; then policy=gi_dp; ov=dim; preset=gi_dp_look; else policy=diffusion; ov="$v"; preset=small_look_target_abs; fi
  folder="$OUT/train_$v"
  log "3/4 train $v ($STEPS steps, batch $BATCH) -> $folder"
  "$BC" run recipes/train.yaml store="$STORE" policy="$policy" overlay="$ov" steps="$STEPS" batch_size="$BATCH" \
    seed="$SEED" out="$folder" $TRAIN_ARGS
  log "4/4 eval $v: single-step trials (seen + unseen), long horizon ($DESIGNS x seeds $LONG_SEEDS)"
  for split in seen unseen; do
    "$PY" -m brickcraft.execution.learned_trials --checkpoint "$folder/policy.pt" --preset "$preset" --overlay "$ov" \
      --split "$split" --per-case "$TRIALS_PER_CASE" --limit "$TRIAL_LIMIT" --out "$folder/trials_$split.json" | tail -1
  done
  for d in $DESIGNS; do
    for s in $LONG_SEEDS; do
      "$BC" run "recipes/$d.yaml" policy="$policy" policy.checkpoint="$folder/policy.pt" policy.overlay="$ov" \
        seed="$s" sim.record=false | tail -1
    done
  done
done
log "done"
