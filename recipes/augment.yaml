# Situated-manual frames for recorded demonstrations (issue 5 item 7): a layer manual_<overlay> beside the raw frames.
#   brickcraft run recipes/augment.yaml                              # dim overlay, colour segmentation, reseg tracking
#   brickcraft run recipes/augment.yaml overlay=bbox                 # the bbox ablation's layer (manual_bbox)
#   brickcraft run recipes/augment.yaml segmenter=oracle             # recorded ground-truth masks (upper bound)
# The overlay style and its parameters come from the overlay config group (stages/overlay/{dim,bbox}.yaml).
# Resumable: episodes whose layer exists (for the same raw npz) are skipped.
defaults:
  - augment: manual
  - overlay: dim
  - _self_
name: augment
seed: 0
executor: process
workers: 2
store: outputs/demos
segmenter: color
tracker: reseg
limit: 0

pipeline:
  episodes:
    uses: augment
    config:
      store: "${store}"
      segmenter: "${segmenter}"
      tracker: "${tracker}"
      limit: "${limit}"
      overlay: "${overlay._stage_}"
      floor: "${oc.select:overlay.floor,0.25}"
      ramp_px: "${oc.select:overlay.ramp_px,10.0}"
      thickness: "${oc.select:overlay.thickness,1}"
  manual:
    map: {over: episodes.items, item: item}
    body:
      aug: {stage: augment.manual, in: {item: item}}
    out: {entries: aug.entry}
  summary: {stage: augment.summary, in: {entries: manual.entries, store: episodes.store}}
