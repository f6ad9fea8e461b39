"""Configuration dataclasses of the diffusion policy, with dict round trip and diffing.

The policy config is a tree of dataclasses. It is embedded in every checkpoint as a plain dict
(``config_to_dict``) so that a checkpoint alone rebuilds the policy (``config_from_dict``), and two
configs are compared key by key (``config_diff``) to refuse a checkpoint that does not match a recipe.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from dataclasses import dataclass, field
from typing import Any

from brickcraft.skills.proprio import RAW_PROPRIO_DIM

VARIANTS = ("brickcraft", "gi_dp")
ENCODERS = ("small", "resnet18")
PROPRIO_ROTATIONS = ("yaw", "quat")
ACTION_FRAMES = ("relative", "absolute", "absolute_pos")
ZOOM_SOURCES = ("workspace", "wrist", "look", "look_top")


@dataclass
class EncoderConfig:
    """Image encoder (one instance per view; same family for every view).

    Attributes:
        name: ``small`` (CNN + spatial softmax, CPU default) or ``resnet18`` (GroupNorm ResNet-18).
        resize: images are resized to ``resize x resize`` px before cropping.
        crop: output crop size in px. ``crop < resize``: random crop in training, center crop at eval.
            ``crop == resize``: random shift by up to ``shift_px`` (replicate padding) in training, none at eval.
        shift_px: random-shift amplitude (used when ``crop == resize``).
        feature_dim: output feature size per image.
        channels: conv widths of the ``small`` CNN (ignored by ``resnet18``).
        strides: conv strides of the ``small`` CNN, one per channel entry.
        keypoints: number of spatial-softmax keypoints of ``small``.
        groups_per_channel: ResNet-18 GroupNorm groups = channels // groups_per_channel.
    """

    name: str = "small"
    resize: int = 96
    crop: int = 96
    shift_px: int = 4
    feature_dim: int = 64
    channels: list[int] = field(default_factory=lambda: [8, 16, 32, 64])
    strides: list[int] = field(default_factory=lambda: [2, 2, 2, 1])
    keypoints: int = 32
    groups_per_channel: int = 16


@dataclass
class TauConfig:
    """Task encoding tau = (tx, ty, tz, ttheta, ref_is_2x4, tgt_is_2x4) -> ``out_dim`` features.

    Attributes:
        max_offset: |tx|, |ty|, |tz| must be <= this (grid units); each component has its own embedding table.
        embed_dim: embedding size per tau component.
        hidden_dim: MLP hidden width.
        out_dim: output size (the paper: 32).
    """

    max_offset: int = 8
    embed_dim: int = 16
    hidden_dim: int = 64
    out_dim: int = 32


@dataclass
class UNetConfig:
    """1D conditional U-Net over the action sequence.

    Attributes:
        down_dims: channel widths per level (len(down_dims) - 1 downsamplings, horizon must divide).
        kernel_size: Conv1d kernel size.
        n_groups: GroupNorm groups in every conv block.
        step_embed_dim: diffusion-step sinusoidal embedding size.
    """

    down_dims: list[int] = field(default_factory=lambda: [32, 64, 128])
    kernel_size: int = 5
    n_groups: int = 8
    step_embed_dim: int = 64


@dataclass
class SchedulerConfig:
    """DDPM training / DDIM sampling (epsilon prediction).

    Attributes:
        num_train_steps: DDPM steps used in training.
        num_inference_steps: DDIM steps at inference.
        beta_schedule: only ``squaredcos_cap_v2``.
        clip_sample: clip the predicted x0 to [-1, 1] (actions are min-max normalized).
        eta: DDIM stochasticity (0 = deterministic).
    """

    num_train_steps: int = 100
    num_inference_steps: int = 10
    beta_schedule: str = "squaredcos_cap_v2"
    clip_sample: bool = True
    eta: float = 0.0


@dataclass
class EMAConfig:
    """EMA with a power-schedule decay ``1 - (1 + step / inv_gamma) ** -power`` clipped to [min, max]."""

    enabled: bool = True
    inv_gamma: float = 1.0
    power: float = 0.75
    min_decay: float = 0.0
    max_decay: float = 0.9999
    update_after_step: int = 0


@dataclass
class TargetHeadConfig:
    """The target head (:mod:`.target_head`; ``policy.target_head.<key>``, needs ``zoom_source: look_top``).

    Attributes:
        enabled: regress the target from the top view and run the policy in the target frame.
        channels: width of the first conv layers (the dilated ones have twice as many).
        max_shift_px: training views are shifted by up to this many pixels each way (labels alike).
        loss_weight: the head's smooth-L1 loss (in mm) is added to the diffusion loss with this weight.
        batch: the head trains on the first this-many samples of each batch (top views repeat per episode).
        m_per_px: the top view's scale (:func:`brickcraft.skills.look.top_view`).
        frame_z: z of proprioception and actions relative to the target's designed body top as well (the
            reference's designed top plus tau's layers: plan symbols and the fixed plate height), so that with
            ``action_frame: absolute_pos`` the seated pose is the same point of every demonstration.
    """

    enabled: bool = False
    channels: int = 16
    max_shift_px: int = 10
    loss_weight: float = 0.05
    batch: int = 32
    m_per_px: float = 0.001
    frame_z: bool = False

    def validate(self) -> "TargetHeadConfig":
        """Raise ValueError naming the first bad field; return self."""
        if self.channels < 8 or self.channels % 8:
            raise ValueError(f"target_head.channels must be a multiple of 8 (>= 8), got {self.channels}")
        if self.max_shift_px < 0:
            raise ValueError(f"target_head.max_shift_px must be >= 0, got {self.max_shift_px}")
        if self.loss_weight <= 0:
            raise ValueError(f"target_head.loss_weight must be > 0, got {self.loss_weight}")
        if self.batch < 1:
            raise ValueError(f"target_head.batch must be >= 1, got {self.batch}")
        if self.m_per_px <= 0:
            raise ValueError(f"target_head.m_per_px must be > 0, got {self.m_per_px}")
        return self


@dataclass
class DiffusionPolicyConfig:
    """The whole policy.

    Attributes:
        variant: ``brickcraft`` (tau + situated manual) or ``gi_dp`` (goal image, no tau; the workspace view
            is then the raw camera frame, not a situated manual).
        use_workspace: feed the workspace view (the situated manual for ``brickcraft``).
        use_zoom: also feed ``zoom_rgb``, a high-resolution crop of the workspace camera centred on the grounded
            reference (its own encoder; :mod:`brickcraft.skills.zoom`). Needs the situated manual (``brickcraft``).
        zoom_source: ``workspace`` (above) or ``wrist``: the fixed window of the 2x hand camera
            (:func:`brickcraft.skills.zoom.wrist_zoom`; any variant), or ``look``: the hand camera's window kept
            from the look pose (:mod:`brickcraft.skills.look`; any variant), with proprioception and actions in the
            look frame (x/y relative to the end effector at the look pose), or ``look_top``: that window resampled
            as a world-aligned top view of the reference's designed top plane
            (:func:`brickcraft.skills.look.top_view`), x/y relative to the point below the camera.
        obs_horizon: observation steps in the condition.
        pred_horizon: predicted action steps.
        action_horizon: executed action steps (``predict_action`` returns this many).
        action_dim: action = ee_pos_m(3), yaw_rad(1), gripper(1) by default.
        proprio_rotation: ``yaw`` (sin, cos of the EE yaw: 9 features) or ``quat`` (4 numbers: 11 features).
        action_frame: ``relative``: the network predicts positions and yaw relative to the end-effector pose of
            the current (latest) observation step, the gripper command as is; ``predict_action`` adds the pose
            back. ``absolute``: world-frame actions as recorded. Relative chunks span a few centimetres instead
            of the whole workspace, so the min-max normalized targets resolve millimetres. ``absolute_pos``:
            positions as they are in the policy's input frame (the target frame behind the look approach, where
            every demonstration ends at the same point), yaw relative as in ``relative``.
        target_head: the target head (:class:`TargetHeadConfig`): with ``look_top``, x/y relative to the target it
            regresses from the top view instead of the view's centre.
        action_soft_m: per action dimension, the companding scale of the action normalizer in the policy frame
            (:class:`~brickcraft.skills.diffusion.normalizer.MinMaxNormalizer`: ``s * asinh((a - c) / s)`` before
            the min-max range; 0 = linear); empty = every dimension linear (every checkpoint before this field).
        action_soft_centre_m: the companding centres (empty = 0).
        seed: seeds weight init and the default inference noise stream.
    """

    variant: str = "brickcraft"
    use_workspace: bool = True
    use_zoom: bool = False
    zoom_source: str = "workspace"
    obs_horizon: int = 2
    pred_horizon: int = 16
    action_horizon: int = 8
    action_dim: int = 5
    proprio_rotation: str = "yaw"
    action_frame: str = "relative"
    action_soft_m: list[float] = field(default_factory=list)
    action_soft_centre_m: list[float] = field(default_factory=list)
    seed: int = 0
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    tau: TauConfig = field(default_factory=TauConfig)
    unet: UNetConfig = field(default_factory=UNetConfig)
    scheduler: SchedulerConfig = field(default_factory=SchedulerConfig)
    ema: EMAConfig = field(default_factory=EMAConfig)
    target_head: TargetHeadConfig = field(default_factory=TargetHeadConfig)

    @property
    def use_tau(self) -> bool:
        """Whether tau enters the condition (BrickCraft only)."""
        return self.variant == "brickcraft"

    @property
    def use_goal(self) -> bool:
        """Whether a goal image enters the condition (GI-DP only)."""
        return self.variant == "gi_dp"

    @property
    def proprio_dim(self) -> int:
        """Proprio features fed to the network (after the rotation conversion)."""
        return 9 if self.proprio_rotation == "yaw" else RAW_PROPRIO_DIM

    def validate(self) -> "DiffusionPolicyConfig":
        """Raise ValueError naming the first inconsistent field; return self."""
        if self.variant not in VARIANTS:
            raise ValueError(f"variant must be one of {VARIANTS}, got {self.variant!r}")
        if self.encoder.name not in ENCODERS:
            raise ValueError(f"encoder.name must be one of {ENCODERS}, got {self.encoder.name!r}")
        if self.proprio_rotation not in PROPRIO_ROTATIONS:
            raise ValueError(f"proprio_rotation must be one of {PROPRIO_ROTATIONS}, got {self.proprio_rotation!r}")
        if self.action_frame not in ACTION_FRAMES:
            raise ValueError(f"action_frame must be one of {ACTION_FRAMES}, got {self.action_frame!r}")
        if self.action_frame in ("relative", "absolute_pos") and self.action_dim < 4:
            raise ValueError(f"action_frame {self.action_frame!r} needs action_dim >= 4 (xyz, yaw, ...), got "
                             f"{self.action_dim}")
        for name in ("action_soft_m", "action_soft_centre_m"):
            v = list(getattr(self, name))
            if v and len(v) != self.action_dim:
                raise ValueError(f"{name} needs {self.action_dim} entries (one per action dimension) or none, got {v}")
        if any(float(v) < 0 for v in self.action_soft_m):
            raise ValueError(f"action_soft_m must be >= 0 (0 = linear), got {list(self.action_soft_m)}")
        if len(self.encoder.strides) != len(self.encoder.channels):
            raise ValueError(f"encoder.strides {self.encoder.strides} and encoder.channels {self.encoder.channels} "
                             "must have the same length")
        if self.encoder.crop > self.encoder.resize:
            raise ValueError(f"encoder.crop ({self.encoder.crop}) must be <= encoder.resize ({self.encoder.resize})")
        if not 1 <= self.action_horizon <= self.pred_horizon - self.obs_horizon + 1:
            raise ValueError(f"action_horizon ({self.action_horizon}) must be in [1, pred_horizon - obs_horizon + 1]"
                             f" = [1, {self.pred_horizon - self.obs_horizon + 1}]")
        levels = len(self.unet.down_dims) - 1
        if self.pred_horizon % (2 ** levels):
            raise ValueError(f"pred_horizon ({self.pred_horizon}) must be divisible by 2**{levels} "
                             f"(unet.down_dims has {levels + 1} levels)")
        if any(c % self.unet.n_groups for c in self.unet.down_dims):
            raise ValueError(f"every unet.down_dims entry {self.unet.down_dims} must be divisible by "
                             f"unet.n_groups={self.unet.n_groups}")
        if self.scheduler.beta_schedule != "squaredcos_cap_v2":
            raise ValueError("scheduler.beta_schedule must be 'squaredcos_cap_v2', "
                             f"got {self.scheduler.beta_schedule!r}")
        if not 1 <= self.scheduler.num_inference_steps <= self.scheduler.num_train_steps:
            raise ValueError("scheduler.num_inference_steps must be in [1, num_train_steps]")
        if self.zoom_source not in ZOOM_SOURCES:
            raise ValueError(f"zoom_source must be one of {ZOOM_SOURCES}, got {self.zoom_source!r}")
        if self.use_zoom and self.zoom_source == "workspace" and self.variant != "brickcraft":
            raise ValueError("use_zoom needs variant 'brickcraft' (the crop is centred on the grounded reference)")
        if self.target_head.enabled:
            self.target_head.validate()
            if not (self.use_zoom and self.zoom_source == "look_top" and self.variant == "brickcraft"):
                raise ValueError("target_head.enabled needs variant 'brickcraft' with use_zoom and zoom_source "
                                 "'look_top' (the head reads the look's top view and tau); use preset small_look_target")
        if not self.use_workspace and self.variant == "brickcraft":
            raise ValueError("variant 'brickcraft' needs use_workspace=True "
                             "(the situated manual is its workspace view)")
        return self


def small_config(**overrides: Any) -> DiffusionPolicyConfig:
    """The CPU default: small CNN + spatial softmax at 96 px."""
    return DiffusionPolicyConfig(**overrides).validate()


def resnet18_config(**overrides: Any) -> DiffusionPolicyConfig:
    """The paper's encoder: GroupNorm ResNet-18, 256 px resize, 224 crop, 512-d features."""
    cfg = DiffusionPolicyConfig(**overrides)
    cfg.encoder = EncoderConfig(name="resnet18", resize=256, crop=224, feature_dim=512)
    return cfg.validate()


def small_zoom_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small`` plus the zoom view: a 3x crop of the workspace camera centred on the grounded reference."""
    overrides.setdefault("use_zoom", True)
    return small_config(**overrides)


def small_wrist_zoom_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small`` plus the wrist zoom: the fixed window of the 2x hand camera beyond the held brick."""
    overrides.setdefault("use_zoom", True)
    overrides.setdefault("zoom_source", "wrist")
    return small_config(**overrides)


def small_look_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small`` plus the look window: the 2x hand camera's centre kept from the look pose, in the look frame."""
    overrides.setdefault("use_zoom", True)
    overrides.setdefault("zoom_source", "look")
    return small_config(**overrides)


def small_look_top_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small`` plus the look window as a world-aligned top view of the reference's top plane."""
    overrides.setdefault("use_zoom", True)
    overrides.setdefault("zoom_source", "look_top")
    return small_config(**overrides)


def small_look_target_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small_look_top`` with the target head: the policy runs relative to the target it regresses from the view."""
    overrides.setdefault("target_head", TargetHeadConfig(enabled=True))
    return small_look_top_config(**overrides)


def small_look_target_abs_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small_look_target`` with x/y/z in the target frame and absolute positions there (the seated pose is one
    point for every demonstration), yaw relative."""
    overrides.setdefault("target_head", TargetHeadConfig(enabled=True, frame_z=True))
    overrides.setdefault("action_frame", "absolute_pos")
    return small_look_top_config(**overrides)


#: ``small_look_target_soft``: the target frame's x/y/z companded 5 mm around the release point (0, 0, -4.5 mm)
SOFT_TARGET_M = [0.005, 0.005, 0.005, 0.0, 0.0]
SOFT_TARGET_CENTRE_M = [0.0, 0.0, -0.0045, 0.0, 0.0]


def small_look_target_soft_config(**overrides: Any) -> DiffusionPolicyConfig:
    """``small_look_target_abs`` with the action normalizer companded around the seated pose
    (:data:`SOFT_TARGET_M`): the last millimetres of x, y and z get about four times the resolution."""
    overrides.setdefault("action_soft_m", list(SOFT_TARGET_M))
    overrides.setdefault("action_soft_centre_m", list(SOFT_TARGET_CENTRE_M))
    return small_look_target_abs_config(**overrides)


PRESETS = ("small", "small_zoom", "small_wrist_zoom", "small_look", "small_look_top", "small_look_target",
           "small_look_target_abs", "small_look_target_soft", "resnet18", "gi_dp", "gi_dp_resnet18", "gi_dp_wrist_zoom", "gi_dp_look")


def preset_config(name: str, **overrides: Any) -> DiffusionPolicyConfig:
    """Named configs for recipes: ``small`` (BrickCraft), ``small_zoom`` (BrickCraft with the zoom view, the CPU
    default since issue 15), ``small_wrist_zoom`` (BrickCraft with the wrist zoom), ``small_look`` (BrickCraft with
    the look window, behind the look approach), ``small_look_top`` (the same window as a world-aligned top view),
    ``small_look_target`` (that view with the target head), ``small_look_target_abs`` (the same, absolute positions
    in a target frame with z), ``small_look_target_soft`` (that with the action normalizer companded around the seated
    pose), ``resnet18`` (BrickCraft, paper encoder), ``gi_dp`` / ``gi_dp_resnet18`` / ``gi_dp_wrist_zoom`` / ``gi_dp_look`` (the goal-image baseline with
    either encoder, or with the wrist zoom or the look window)."""
    if name not in PRESETS:
        raise ValueError(f"unknown policy preset {name!r}; expected one of {PRESETS}")
    if name.startswith("gi_dp"):
        overrides.setdefault("variant", "gi_dp")
    if name == "small_zoom":
        return small_zoom_config(**overrides)
    if name.endswith("wrist_zoom"):
        return small_wrist_zoom_config(**overrides)
    if name.endswith("_look"):
        return small_look_config(**overrides)
    if name.endswith("_look_top"):
        return small_look_top_config(**overrides)
    if name.endswith("_look_target"):
        return small_look_target_config(**overrides)
    if name == "small_look_target_soft":
        return small_look_target_soft_config(**overrides)
    if name.endswith("_look_target_abs"):
        return small_look_target_abs_config(**overrides)
    return resnet18_config(**overrides) if name.endswith("resnet18") else small_config(**overrides)


def _plain(value: Any) -> Any:
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    return value


def config_to_dict(cfg: Any) -> dict[str, Any]:
    """Nested dataclass -> nested dict of plain Python values (lists, not tuples)."""
    return _plain(dataclasses.asdict(cfg))


def config_from_dict(cls: type, data: dict[str, Any], _where: str = "") -> Any:
    """Nested dict -> dataclass ``cls``; raises ValueError naming unknown keys."""
    fields = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(data) - set(fields))
    if unknown:
        raise ValueError(f"unknown config keys for {cls.__name__}: {[_where + k for k in unknown]}")
    kwargs: dict[str, Any] = {}
    for name, value in data.items():
        sub = _dataclass_type(cls, name)
        kwargs[name] = config_from_dict(sub, value, f"{_where}{name}.") if sub is not None else value
    return cls(**kwargs)


def _dataclass_type(cls: type, name: str) -> type | None:
    fld = next(f for f in dataclasses.fields(cls) if f.name == name)
    if fld.default_factory is not dataclasses.MISSING:  # type: ignore[misc]
        probe = fld.default_factory()  # type: ignore[misc]
        if dataclasses.is_dataclass(probe):
            return type(probe)
    return None


def flatten(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``."""
    out: dict[str, Any] = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def config_diff(a: dict[str, Any], b: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """Dotted keys whose values differ between two config dicts -> (a value, b value)."""
    fa, fb = flatten(a), flatten(b)
    missing = "<absent>"
    return {k: (fa.get(k, missing), fb.get(k, missing)) for k in sorted(set(fa) | set(fb))
            if fa.get(k, missing) != fb.get(k, missing)}


def signature(data: Any) -> str:
    """Short stable hash (sha256, 16 hex digits) of a JSON-serialisable value."""
    text = json.dumps(_plain(data), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()[:16]
