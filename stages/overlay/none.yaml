# No situated manual: the raw workspace image.
_stage_: overlay.none
