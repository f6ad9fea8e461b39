"""perception: situated manuals from pixels.

Reference rendering (``render``), segmentation (``segmentation``, ``unet``), ECC alignment (``alignment``),
mask tracking (``tracking``), overlays (``overlay``), visual pre/post-conditions (``verification``), randomized
labelled scenes (``scenes``), picture sheets (``sheet``), measurements (``bench``, ``evaluate``); engine
adapters in ``stages``. See docs/perception.md.
"""
