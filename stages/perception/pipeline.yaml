# The perception pipeline for sim.execute_plan's `perception` input (docs/pixels.md). A recipe passes the five
# selected group options in (recipes/castle.yaml):
#   perception: {stage: perception.pipeline, config: {segmentation: "${segmentation}", alignment: "${alignment}",
#                tracking: "${tracking}", overlay: "${overlay}", verification: "${verification}"}}
# {} for a group = its default option (unet, ecc, reseg, dim, visual); an option may name any registered stage
# whose ports fit the phase (docs/engine.md "Phases"): a wrong one is refused before the run.
_stage_: perception.pipeline
segmentation: {}
alignment: {}
tracking: {}
overlay: {}
verification: {}
track_every: 1      # track + overlay every N control cycles (each costs one workspace render)
sheets: true        # sheets/step_XX.png in the executor's run folder
unet_checkpoint: "" # weights for segmentation=unet when its checkpoint is "": a path or a name in brickcraft/perception/weights/
