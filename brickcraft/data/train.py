"""Training the diffusion policy from an episode store (domain side of the ``train.diffusion`` stage).

It lives in ``data`` because it joins the layers below: the store, the policy (``skills``) and, with
``rollouts > 0``, closed-loop trials (``execution``).

:func:`train_from_store` builds the training set from an :class:`~brickcraft.data.store.EpisodeStore`
(``manual_<overlay>`` layer as the workspace view for BrickCraft; raw frames + goal images for GI-DP), builds
the policy from a preset (+ overrides), and runs :func:`~brickcraft.skills.diffusion.train_policy` with
resume from ``<out>/checkpoints/latest.pt`` when it exists. The checkpoint's ``extra`` records the exact
command line, the seed, the overlay and the store it was trained on.
"""

from __future__ import annotations

import shlex
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable

from brickcraft.skills.learned import expected_policy_config

#: the look's top view's half width (m; 96 px at 1 mm): a reference farther from its centre is not in the view
LOOK_VIEW_HALF_M = 0.048


@dataclass
class TrainSettings:
    """What to train and how long.

    Attributes:
        preset: policy preset: ``small`` | ``resnet18`` (BrickCraft) | ``gi_dp`` | ``gi_dp_resnet18``.
        policy: nested overrides of the preset's config (e.g. ``{unet: {down_dims: [64, 128, 256]}}``).
        overlay: ``dim`` | ``bbox``: BrickCraft trains on the ``manual_<overlay>`` layer.
        goal: GI-DP goal images: ``mix`` (rendered for even, real for odd episodes, as the paper) |
            ``rendered`` | ``real``.
        skills: skills to train on ([] = all).
        per_skill: train on at most this many demonstrations per skill, evenly spaced over the store's (the
            data-scaling rows); 0 = all.
        split: demonstration split.
        extra_stores: more episode stores whose episodes join the training set, loaded the same way (e.g. the
            takeover demonstrations of :mod:`brickcraft.data.takeover` beside the plain ones); each must hold the
            views the policy reads.
        max_ref_offset_m: look-frame policies: leave out demonstrations whose reference lies farther than this
            (along x or y) from the point below the hand camera at the look pose, i.e. outside the look's view
            (``EpisodeStore.as_training_dataset``); the episodes left out are logged and recorded in the
            checkpoint's ``extra["dropped"]``. ``None``: :data:`LOOK_VIEW_HALF_M` for a look-frame policy, off
            otherwise; 0 = keep all.
        steps, batch_size, lr, warmup_steps, grad_clip: optimisation (``TrainConfig``).
        checkpoint_every, plot_every: periodic ``checkpoints/latest.pt`` / ``loss_curve.png``.
        num_threads: torch threads (1 on a shared machine).
        resume: continue from ``<out>/checkpoints/latest.pt`` when present.
        rollouts: small closed-loop rollouts after every periodic checkpoint and at the end: this many single-step
            trials (``brickcraft.execution.rollouts``; ``rollouts.jsonl`` + ``rollouts.png``). 0 = off.
        rollout_split: structures of those trials (``seen`` | ``unseen``).
        rollout_eval_dir: evaluation-set folder of those trials.
        rollout_max_cycles: cycle limit of each of those trials.
    """

    preset: str = "small"
    policy: dict = field(default_factory=dict)
    overlay: str = "dim"
    goal: str = "mix"
    skills: list = field(default_factory=list)
    per_skill: int = 0
    split: str = "seen"
    extra_stores: list = field(default_factory=list)
    max_ref_offset_m: float | None = None
    steps: int = 20000
    batch_size: int = 64
    lr: float = 1e-4
    warmup_steps: int = 500
    grad_clip: float = 1.0
    checkpoint_every: int = 1000
    plot_every: int = 1000
    num_threads: int = 1
    resume: bool = True
    rollouts: int = 0
    rollout_split: str = "seen"
    rollout_eval_dir: str = "designs/eval"
    rollout_max_cycles: int = 200


@dataclass
class TrainOutcome:
    """What :func:`train_from_store` produced."""

    checkpoint: Path
    loss_curve_png: Path
    steps: int
    final_loss: float
    samples_per_s: float
    wall_s: float
    num_episodes: int
    resumed_from_step: int
    rollouts: list = field(default_factory=list)
    rollout_wall_s: float = 0.0
    num_dropped: int = 0


def command_line() -> str:
    """The current process's command line, shell-quoted (recorded in checkpoints)."""
    argv = list(sys.argv)
    if argv:
        argv[0] = Path(argv[0]).name
    return " ".join(shlex.quote(a) for a in argv)


def load_dataset(store: Any, s: TrainSettings, variant: str, zoom: bool = False, look_frame: str = ""):
    """The store's episodes as an ``EpisodeDataset`` for ``variant`` (``brickcraft`` | ``gi_dp``); ``zoom``: with
    the recorded ``zoom_rgb`` view (a ``use_zoom`` policy); ``look_frame``: ``window`` | ``top`` | ``target`` |
    ``target_xyz``, proprio and actions in the look frame (a ``zoom_source: look`` | ``look_top`` policy, ``target``
    with the target head, ``target_xyz`` with its ``frame_z``; ``EpisodeStore.as_training_dataset``)."""
    skills = list(s.skills) or None
    s.overlay = s.overlay.removeprefix("overlay.")  # a style name or the overlay group's stage name
    if s.max_ref_offset_m is None:
        s.max_ref_offset_m = LOOK_VIEW_HALF_M if look_frame else 0.0
    if isinstance(s.max_ref_offset_m, bool) or not isinstance(s.max_ref_offset_m, (int, float)):
        raise ValueError(f"train: max_ref_offset_m must be a number (m) or null, got {s.max_ref_offset_m!r}")
    if s.max_ref_offset_m and not look_frame:
        raise ValueError(f"train: max_ref_offset_m={s.max_ref_offset_m} needs a look-frame policy (a preset with "
                         f"zoom_source look | look_top); set train.max_ref_offset_m=0")
    look = {"look_frame": look_frame, "max_ref_offset_m": float(s.max_ref_offset_m)}
    if variant == "gi_dp":
        return store.as_training_dataset(skills, s.split, workspace="raw", goal=s.goal, per_skill=s.per_skill,
                                         zoom=zoom, **look)
    if s.overlay not in ("dim", "bbox"):
        raise ValueError(f"train: overlay must be 'dim' or 'bbox', got {s.overlay!r}")
    return store.as_training_dataset(skills, s.split, workspace=f"manual_{s.overlay}", per_skill=s.per_skill,
                                     zoom=zoom, **look)


def _recorded_start(store: Any) -> str:
    """Where the store's demonstrations started (``held`` | ``staging`` | ``hover`` | ``coarse``; ``""`` when
    unrecorded): a ``hover`` or ``coarse`` checkpoint runs behind the coarse approach (``LearnedConfig.approach``)."""
    rec = store.recorded_settings() if callable(getattr(store, "recorded_settings", None)) else None
    return str((rec or {}).get("start", ""))


def train_from_store(store: Any, s: TrainSettings, out_dir: str | Path, seed: int = 0,
                     wrap_steps: Callable[[range], Iterable[int]] | None = None,
                     progress: Callable[[int, int, float], None] | None = None,
                     command: str | None = None) -> TrainOutcome:
    """Train a policy on ``store`` into ``out_dir`` (``policy.pt``, ``checkpoints/latest.pt``, ``loss_curve.png``).

    ``policy.pt`` is written without the optimiser and LR-schedule state (inference only, about half the size);
    ``checkpoints/latest.pt`` keeps them for resuming.

    Args:
        store: an ``EpisodeStore`` (augmented for BrickCraft).
        s: settings.
        out_dir: output folder; a ``checkpoints/latest.pt`` there is resumed when ``s.resume``.
        seed: policy init + training randomness.
        wrap_steps: progress-bar wrapper of the step range (``ctx.progress``).
        progress: per-step callback (step, total, loss).
        command: recorded in the checkpoint (default: this process's command line).
    """
    from brickcraft.data.store import EpisodeStore
    from brickcraft.skills.diffusion import DiffusionPolicy, TrainConfig, read_checkpoint, train_policy

    out = Path(out_dir)
    cfg = expected_policy_config(s.preset, s.policy)
    cfg.seed = int(seed)
    extra = [EpisodeStore(p) for p in s.extra_stores]
    for st in [store, *extra]:
        _check_zoom_source(st, cfg)
    target = "target_xyz" if cfg.target_head.frame_z else "target"
    frames = {"look": "window", "look_top": target if cfg.target_head.enabled else "top"}
    look_frame = frames.get(cfg.zoom_source, "") if cfg.use_zoom else ""
    dataset = load_dataset(store, s, cfg.variant, zoom=bool(cfg.use_zoom), look_frame=look_frame)
    for st in extra:
        more = load_dataset(st, s, cfg.variant, zoom=bool(cfg.use_zoom), look_frame=look_frame)
        print(f"train: {len(more)} more episodes from {st.root}", file=sys.stderr)
        dataset = type(dataset)(dataset.episodes + more.episodes, dataset.dropped + more.dropped)
    tc = TrainConfig(steps=s.steps, batch_size=s.batch_size, lr=s.lr, warmup_steps=s.warmup_steps,
                     grad_clip=s.grad_clip, seed=int(seed), checkpoint_every=s.checkpoint_every,
                     plot_every=s.plot_every, num_threads=s.num_threads)
    policy = DiffusionPolicy(cfg)
    latest = out / "checkpoints" / "latest.pt"
    resume = latest if s.resume and latest.is_file() else None
    start = int(read_checkpoint(resume)["extra"].get("step", 0)) if resume is not None else 0
    info = {"command": command if command is not None else command_line(), "seed": int(seed),
            "preset": s.preset, "overlay": s.overlay if cfg.variant == "brickcraft" else "",
            "goal": s.goal if cfg.variant == "gi_dp" else "", "store": str(getattr(store, "root", store)),
            "skills": list(s.skills), "per_skill": int(s.per_skill), "split": s.split,
            "num_episodes": len(dataset), "start": _recorded_start(store),
            "extra_stores": [str(st.root) for st in extra]}
    if look_frame:
        info.update(max_ref_offset_m=float(s.max_ref_offset_m), dropped=list(dataset.dropped))
    for d in dataset.dropped:
        print(f"train: left out episode {d['episode']} ({d['case']}): its reference is {d['ref_offset_m']} m from "
              f"the look's centre (max_ref_offset_m={s.max_ref_offset_m})", file=sys.stderr)
    _patch_extra(policy, info)
    hook = None
    if s.rollouts > 0:
        from brickcraft.execution.rollouts import RolloutHook  # imports torch-heavy trial code only when asked

        hook = RolloutHook(out, s.preset, s.overlay, s.rollouts, s.rollout_split, s.rollout_eval_dir,
                           policy_overrides=s.policy, max_cycles=s.rollout_max_cycles, start=info["start"])
    t0 = time.perf_counter()
    r = train_policy(policy, dataset, tc, out, progress=progress, resume_from=resume, wrap_steps=wrap_steps,
                     on_checkpoint=hook)
    # the final policy.pt drops the optimiser / LR state (half the file); checkpoints/latest.pt keeps it for resume
    slim = {k: v for k, v in read_checkpoint(r.checkpoint)["extra"].items() if k not in ("optimizer", "lr_schedule")}
    policy.save_checkpoint(r.checkpoint, slim)
    if hook is not None:
        hook(r.steps, policy, r.checkpoint)
    wall = time.perf_counter() - t0
    final = float(sum(r.losses[-50:]) / len(r.losses[-50:])) if r.losses else float("nan")
    return TrainOutcome(r.checkpoint, r.loss_curve_png, r.steps, final, r.samples_per_s, wall, len(dataset), start,
                        hook.history() if hook is not None else [], hook.wall_s if hook is not None else 0.0,
                        len(dataset.dropped))


def _check_zoom_source(store: Any, cfg: Any) -> None:
    """The one ``zoom_rgb`` key holds either crop: a ``use_zoom`` policy needs a store that recorded its own."""
    if not cfg.use_zoom:
        return
    rec = store.recorded_settings() if callable(getattr(store, "recorded_settings", None)) else None
    held = str((rec or {}).get("zoom_source", "workspace"))
    if held != {"look_top": "look"}.get(cfg.zoom_source, cfg.zoom_source):  # the top view is made from it
        raise ValueError(f"train: the policy reads the {cfg.zoom_source} zoom but {getattr(store, 'root', store)} "
                         f"recorded the {held} one (collect with collect.zoom_source={cfg.zoom_source})")


def _patch_extra(policy: Any, info: dict) -> None:
    """Make every checkpoint this policy writes carry ``info`` in its ``extra`` (command, seed, overlay...)."""
    save = policy.save_checkpoint

    def save_with_info(path, extra=None):
        return save(path, {**(extra or {}), **info})

    policy.save_checkpoint = save_with_info
