"""The tau-conditioned diffusion policy (BrickCraft) and its goal-image baseline (GI-DP).

Public API::

    from brickcraft.skills.diffusion import (DiffusionPolicy, DiffusionPolicyConfig, EncoderConfig,
        small_config, resnet18_config, preset_config, load_checkpoint, CheckpointConfigMismatch,
        EpisodeDataset, SequenceSampler, TrainConfig, train_policy, ObservationHistory, policy_eigencam)
"""

from .checkpoint import CheckpointConfigMismatch, load_checkpoint, read_checkpoint, save_checkpoint
from .config import (DiffusionPolicyConfig, EMAConfig, EncoderConfig, SchedulerConfig, TauConfig, UNetConfig,
                     config_from_dict, config_to_dict, preset_config, resnet18_config, small_config)
from .dataset import EpisodeDataset, SequenceSampler
from .eigencam import eigencam_map, overlay_heatmap, policy_eigencam
from .history import ObservationHistory
from .policy import DiffusionPolicy
from .scheduler import DDIMScheduler
from .train import TrainConfig, TrainResult, train_policy

__all__ = [
    "CheckpointConfigMismatch", "DDIMScheduler", "DiffusionPolicy", "DiffusionPolicyConfig", "EMAConfig",
    "EncoderConfig", "EpisodeDataset", "ObservationHistory", "SchedulerConfig", "SequenceSampler", "TauConfig",
    "TrainConfig", "TrainResult", "UNetConfig", "config_from_dict", "config_to_dict", "eigencam_map",
    "load_checkpoint", "overlay_heatmap", "policy_eigencam", "preset_config", "read_checkpoint", "resnet18_config",
    "save_checkpoint", "small_config", "train_policy",
]
