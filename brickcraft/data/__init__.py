"""Demonstration datasets: the on-disk episode store, the per-cycle recorder, collection and augmentation.

* :mod:`brickcraft.data.store`: ``EpisodeStore`` (one folder per dataset, one npz per episode, an index).
* :mod:`brickcraft.data.recorder`: ``EpisodeRecorder`` (10 Hz buffers) and ``RecordingPolicy`` (runner hook).
* :mod:`brickcraft.data.collect`: ``collect_demos`` / ``record_demo`` with the scripted expert.
* :mod:`brickcraft.data.augment`: ``augment_episode`` (situated-manual layers).
* :mod:`brickcraft.data.stages`: engine adapters (``collect.*``, ``augment.*``, ``data.store``).
"""

from brickcraft.data.store import EpisodeRef, EpisodeStore, StoreError

__all__ = ["EpisodeRef", "EpisodeStore", "StoreError"]
