"""Engine adapters of the data package: demonstration collection, augmentation, opening a store, training on it.

Recipes map the per-episode stages over the process executor::

    collect.demos   -> jobs (one per demonstration)   collect.episode (map body)  -> collect.summary
    augment.episodes -> items (one per episode)       augment.manual (map body)   -> augment.summary

Per-episode stages are not cached by the engine: the store itself is the record of what is done (an episode
counts once its npz and index line exist), so a killed run resumes where it stopped and a deleted store is
really recomputed.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from brickcraft.data.augment import AugmentSettings, augment_episode
from brickcraft.data.collect import DemoJob, DemoSettings, plan_demo_jobs, record_demo, recording_settings, split_count
from brickcraft.data.store import EpisodeStore, StoreError
from brickcraft.data.train import TrainSettings, train_from_store
from brickcraft.engine.codec import CodecError, register_codec
from brickcraft.engine.stage import Stage, register
from brickcraft.execution.cases import seen_cases
from brickcraft.execution.staging import distance_summary


def _decode_store(v: Any) -> EpisodeStore:
    # A cache hit of data.store is keyed on the store's content digest, so reopening the folder gives the same
    # data; a folder that is gone or broken since makes the entry a miss, not a crash.
    if not isinstance(v, dict) or type(v.get("root")) is not str:
        raise CodecError("an episode store entry needs its folder ('root')")
    try:
        return EpisodeStore(v["root"])
    except StoreError as exc:
        raise CodecError(f"episode store no longer opens: {exc}") from None


# Cache codec of the data.store output: the store is its folder (the episodes stay on disk, never in the cache).
register_codec("data.EpisodeStore", EpisodeStore, lambda st: {"root": str(st.root)}, _decode_store)


def _metrics(ctx: Any, m: dict) -> None:
    if hasattr(ctx, "add_metrics"):
        ctx.add_metrics(m)


def _info(ctx: Any, msg: str, *args: Any) -> None:
    log = getattr(ctx, "log", None)
    if log is not None:
        log.info(msg, *args)


@dataclass
class CollectConfig(DemoSettings):
    """Demonstration collection plan: the recording settings (every :class:`DemoSettings` field) plus where and
    how many.

    Attributes:
        out: dataset folder (created; an existing one is resumed).
        eval_dir: evaluation-set folder with ``index.yaml``.
        split: which structures to demonstrate on (the paper: ``seen``).
        skills: skills to collect.
        episodes_per_skill: demonstrations per skill, spread evenly over its structures.
        seed: collection seed (trial seeds derive from it, the case order and the repetition).
    """

    out: str = "outputs/demos"
    eval_dir: str = "designs/eval"
    split: str = "seen"
    skills: list = field(default_factory=lambda: ["stack", "stack_offset", "beside"])
    episodes_per_skill: int = 230
    seed: int = 0


@register("collect.demos")
class CollectDemosStage(Stage):
    """Create (or reopen) the dataset and list one job per demonstration; map ``collect.episode`` over them.

    Reopening a store recorded with other settings (``image_size``, ``masks``, noise, DART, ...) fails here,
    before any job exists, with every differing key named.
    """

    version = "1"
    inputs: dict = {}
    outputs = {"jobs": list[DemoJob], "store": str}
    cacheable = False
    input_files = {"eval_dir": "dir"}  # not 'out': that store is created (or resumed) here
    Config = CollectConfig

    def run(self, ctx: Any) -> dict[str, Any]:
        c = self.config
        settings = DemoSettings(**{f.name: getattr(c, f.name) for f in fields(DemoSettings)})
        store = EpisodeStore.create(c.out, (c.image_size, c.image_size),
                                    creator={"stage": "collect.demos", "config": asdict(c)},
                                    recording=recording_settings(settings))
        removed = store.clean_temp()
        cases, files, counts = [], [], []
        for skill in c.skills:
            rows = seen_cases(c.eval_dir, [skill], c.split)
            cases += [r[0] for r in rows]
            files += [r[1] for r in rows]
            counts += split_count(c.episodes_per_skill, len(rows))
        jobs = plan_demo_jobs(cases, counts, c.seed, c.out, settings, files)
        done = sum(store.has(j.episode) for j in jobs)
        _info(ctx, "collect.demos: %d jobs over %d cases, %d already done, %d orphan files to redo, %d temp removed",
              len(jobs), len(cases), done, len(store.orphans()), len(removed))
        _metrics(ctx, {"collect/jobs": len(jobs), "collect/already_done": done})
        return {"jobs": jobs, "store": str(store.root)}


@register("collect.episode")
class CollectEpisodeStage(Stage):
    """Record one demonstration into the store (skipped when it is already there); returns its index entry."""

    version = "1"
    inputs = {"job": DemoJob}
    outputs = {"entry": dict}
    cacheable = False

    def run(self, ctx: Any, job: DemoJob) -> dict[str, Any]:
        return {"entry": record_demo(job)}


def _rate(entries: list[dict]) -> float:
    new = [e["wall_s"] for e in entries if not e.get("resumed") and e.get("recorded", True) and "wall_s" in e]
    return 60.0 / float(np.mean(new)) if new and float(np.mean(new)) > 0 else 0.0


@register("collect.summary")
class CollectSummaryStage(Stage):
    """Summarise a collection: counts, success per skill, recording speed; outputs the opened store."""

    version = "1"
    inputs = {"entries": list[dict], "store": str}
    outputs = {"store": EpisodeStore, "metrics": dict}
    cacheable = False

    def run(self, ctx: Any, entries: list[dict], store: str) -> dict[str, Any]:
        st = EpisodeStore(store)
        lost = [e for e in entries if e.get("recorded") is False]
        if lost and getattr(ctx, "log", None) is not None:
            ctx.log.warning("collect.summary: %d demonstration(s) not recorded (the approach before the expert "
                            "failed): %s", len(lost), ", ".join(f"{e['episode']} {e['case']} ({e['failure']})"
                                                                 for e in lost))
        m: dict[str, float] = {"demos/episodes": len(entries), "demos/new": sum(not e.get("resumed") for e in entries),
                               "demos/unrecorded": len(lost),
                               "demos/success_rate": float(np.mean([bool(e["success"]) for e in entries]))
                               if entries else 0.0,
                               "demos/steps": int(sum(e["steps"] for e in entries)),
                               "demos/episodes_per_min_per_process": round(_rate(entries), 2),
                               # the scripted demonstrator and the ground-truth masks are privileged (and the held start, where used)
                               "privileged": 1}
        m.update(distance_summary(e["start_to_target_xy_m"] for e in entries
                                  if e.get("start_to_target_xy_m") is not None))
        for skill in sorted({e["skill"] for e in entries}):
            es = [e for e in entries if e["skill"] == skill]
            m[f"demos/{skill}/episodes"] = len(es)
            m[f"demos/{skill}/success_rate"] = float(np.mean([bool(e["success"]) for e in es]))
        _metrics(ctx, m)
        _info(ctx, "collect.summary: %s", m)
        return {"store": st, "metrics": m}


@dataclass
class AugmentConfig(AugmentSettings):
    """Augmentation plan: the grounding pipeline (every :class:`AugmentSettings` field; ``overlay`` may also be
    the overlay group's stage name, ``overlay.dim``) plus which store and episodes.

    Attributes:
        store: dataset folder.
        skill, split: only these episodes ("" = all).
        success_only: only successful demonstrations.
        limit: at most this many episodes (0 = all).
        overwrite: redo episodes whose layer exists.
    """

    store: str = "outputs/demos"
    skill: str = ""
    split: str = ""
    success_only: bool = True
    limit: int = 0
    overwrite: bool = False


@dataclass
class AugmentItem:
    """One episode to augment (picklable for process pools)."""

    store: str
    episode: int
    settings: AugmentSettings
    overwrite: bool = False


@register("augment.episodes")
class AugmentEpisodesStage(Stage):
    """List the episodes to augment; map ``augment.manual`` over them."""

    version = "1"
    inputs: dict = {}
    outputs = {"items": list[AugmentItem], "store": str}
    cacheable = False
    input_files = {"store": "dir", "checkpoint": "file"}
    Config = AugmentConfig

    def run(self, ctx: Any) -> dict[str, Any]:
        c = self.config
        st = EpisodeStore(c.store)
        refs = st.episodes(c.skill or None, c.split or None, True if c.success_only else None)
        if c.limit > 0:
            refs = refs[:c.limit]
        style = c.overlay.removeprefix("overlay.")  # a style name or the overlay group's stage name
        if style not in ("dim", "bbox"):
            raise ValueError(f"augment.episodes: overlay {c.overlay!r} cannot make a situated manual (dim, bbox)")
        s = AugmentSettings(**{**{f.name: getattr(c, f.name) for f in fields(AugmentSettings)}, "overlay": style})
        _info(ctx, "augment.episodes: %d episodes -> layer %s", len(refs), s.layer)
        return {"items": [AugmentItem(str(st.root), r.episode, s, c.overwrite) for r in refs], "store": str(st.root)}


@register("augment.manual")
class AugmentManualStage(Stage):
    """Render -> segment -> align -> track -> overlay over one episode; writes its ``manual_<overlay>`` layer."""

    version = "1"
    inputs = {"item": AugmentItem}
    outputs = {"entry": dict}
    cacheable = False

    def run(self, ctx: Any, item: AugmentItem) -> dict[str, Any]:
        e = augment_episode(EpisodeStore(item.store), item.episode, item.settings, item.overwrite)
        return {"entry": e}


@register("augment.summary")
class AugmentSummaryStage(Stage):
    """Summarise augmentation: grounded fraction and reference-mask IoU against the recorded ground truth."""

    version = "1"
    inputs = {"entries": list[dict], "store": str}
    outputs = {"store": EpisodeStore, "metrics": dict}
    cacheable = False

    def run(self, ctx: Any, entries: list[dict], store: str) -> dict[str, Any]:
        m: dict[str, float] = {"augment/episodes": len(entries),
                               "augment/new": sum(not e.get("resumed") for e in entries)}
        if entries:
            m["augment/grounded_rate"] = float(np.mean([bool(e["grounded"]) for e in entries]))
            ious = [e["ref_iou_mean"] for e in entries if "ref_iou_mean" in e]
            if ious:
                m["augment/ref_iou_mean"] = float(np.mean(ious))
                m["augment/ref_iou_first_median"] = float(np.median([e["ref_iou_first"] for e in entries
                                                                     if "ref_iou_first" in e]))
            walls = [e["wall_s"] for e in entries if not e.get("resumed")]
            if walls:
                m["augment/episodes_per_min_per_process"] = round(60.0 / float(np.mean(walls)), 2)
        _metrics(ctx, m)
        return {"store": EpisodeStore(store), "metrics": m}


@dataclass
class OpenConfig:
    """``path``: dataset folder."""

    path: str = "outputs/demos"


@register("data.store")
class OpenStoreStage(Stage):
    """Open an episode store (e.g. for training); cached on the store's content digest."""

    version = "1"
    seeded = False
    inputs: dict = {}
    outputs = {"store": EpisodeStore}
    Config = OpenConfig
    input_files = {"path": "dir"}

    def cache_salt(self) -> Any:
        try:
            return EpisodeStore(self.config.path).digest()
        except Exception as exc:  # a missing store fails in run() with a clear message
            return f"unreadable: {exc}"

    def run(self, ctx: Any) -> dict[str, Any]:
        return {"store": EpisodeStore(self.config.path)}


# --- training on a store ------------------------------------------------------------------------------------------
@dataclass
class TrainStageConfig(TrainSettings):
    """``TrainSettings`` plus ``out``: training folder ("" = this node's run folder)."""

    out: str = ""


@register("train.diffusion")
class TrainDiffusionStage(Stage):
    """Train a diffusion policy on an episode store; outputs the final checkpoint path.

    Cached on the store's digest + config + seed: a re-run reuses the trained checkpoint.
    """

    version = "1"
    inputs = {"store": EpisodeStore}
    outputs = {"checkpoint": str, "metrics": dict}
    Config = TrainStageConfig

    def cache_salt(self) -> Any:
        """The extra stores' content digests (the main store's comes with its input)."""
        out = []
        for p in self.config.extra_stores:
            try:
                out.append(EpisodeStore(p).digest())
            except Exception as exc:  # a missing store fails in run() with a clear message
                out.append(f"unreadable {p}: {exc}")
        return out or None

    def run(self, ctx, store):
        c = self.config
        settings = TrainSettings(**{f.name: getattr(c, f.name) for f in fields(TrainSettings)})
        out = Path(c.out) if c.out else Path(getattr(ctx, "run_dir", "outputs/train"))
        prog = getattr(ctx, "progress", None)
        wrap = (lambda steps: prog(steps, total=len(steps), desc="train")) if prog is not None else None
        r = train_from_store(store, settings, out, int(getattr(ctx, "seed", 0)), wrap_steps=wrap)
        m = {"train/final_loss": round(r.final_loss, 6), "train/samples_per_s": round(r.samples_per_s, 2),
             "train/wall_s": round(r.wall_s, 2), "train/steps": r.steps, "train/episodes": r.num_episodes,
             "train/dropped": r.num_dropped,
             "train/resumed_from_step": r.resumed_from_step}
        if r.rollouts:
            m["train/rollout_success"] = round(r.rollouts[-1]["success_rate"], 4)
            m["train/rollout_wall_s"] = round(r.rollout_wall_s, 2)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("trained %s: %s (loss curve %s)", settings.preset, r.checkpoint, r.loss_curve_png)
        return {"checkpoint": str(Path(r.checkpoint).resolve()), "metrics": m}
