"""Demonstration collection: the scripted expert on seeded single-step trials, recorded into an EpisodeStore.

Each demonstration is one single-step trial as ``brickcraft.sim.execute.run_skill_trial`` runs it (the base
structure built, the target held above, the expert placing it), in a world reset from the trial seed
(placement, camera jitter, light, distractors), with waypoint noise from the same seed. Episode numbers and
seeds depend only on (seed, case order, repetition), so a resumed or parallel collection records the same data.
The recording settings (:func:`recording_settings`) go into the store's ``meta.json``; a collection resumed with
other settings is refused before it records anything.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from brickcraft.data.recorder import EpisodeRecorder, RecordingPolicy
from brickcraft.data.store import EpisodeStore, StoreError


@dataclass
class DemoSettings:
    """Everything about a demonstration except its case and seed (picklable, for process pools).

    Attributes:
        image_size: workspace and wrist image size (pixels, square).
        randomize: randomize placement, camera, light, distractors, feeder (the sim's TrialConfig defaults).
        max_cycles: policy cycle limit.
        noise_xy_mm, noise_z_mm, noise_yaw_deg: expert waypoint noise on the free-space waypoints.
        align_noise_mm: noise on the aligned / press waypoints (keep below the 3 mm capture tolerance).
        masks: record ground-truth masks.
        dart_xy_mm: DART-style executed x/y perturbation during the descent (``ScriptedConfig.dart_xy_mm``;
            the recorded action is the unperturbed one).
    """

    image_size: int = 96
    randomize: bool = True
    max_cycles: int = 200
    noise_xy_mm: float = 2.0
    noise_z_mm: float = 0.0
    noise_yaw_deg: float = 2.0
    align_noise_mm: float = 0.3
    masks: bool = True
    dart_xy_mm: float = 0.0


#: The demonstrating policy, recorded with the settings (the scripted expert is the only one collection runs).
POLICY = "scripted_expert"


def recording_settings(settings: DemoSettings) -> dict[str, Any]:
    """What ``meta.json`` records as ``recording``: every :class:`DemoSettings` field plus the policy."""
    return {**asdict(settings), "policy": POLICY}


def stored_recording(meta: dict[str, Any]) -> dict[str, Any] | None:
    """The recording settings a store's ``meta.json`` records, or None when it records none.

    ``meta.recording`` where present. A store written before that field existed has its settings in the creator
    record its collection wrote: ``collect.demos`` stored its whole config as ``creator.config``,
    :func:`collect_demos` its settings as ``creator.settings``. Either way a :class:`DemoSettings` field added
    since the store was written takes its default, which is how that store was recorded.
    """
    rec = meta.get("recording")
    if not isinstance(rec, dict):
        creator = meta.get("creator") if isinstance(meta.get("creator"), dict) else {}
        src = creator.get("config") if creator.get("stage") == "collect.demos" else creator.get("settings")
        if not isinstance(src, dict):
            return None
        rec = {**{k: src[k] for k in asdict(DemoSettings()) if k in src}, "policy": POLICY}
    return {**recording_settings(DemoSettings()), **rec}


@dataclass
class DemoJob:
    """One demonstration to record: episode number, its case, trial seed and where it goes."""

    episode: int
    case: Any  # brickcraft.evaluation.skill_cases.SkillCase
    seed: int
    store: str
    case_file: str = ""
    settings: DemoSettings = field(default_factory=DemoSettings)


def trial_seed(seed: int, case_index: int, rep: int) -> int:
    """The trial seed of repetition ``rep`` of case ``case_index`` (independent of how many are collected)."""
    return int(np.random.SeedSequence([int(seed), int(case_index), int(rep)]).generate_state(1)[0])


def split_count(total: int, n_cases: int) -> list[int]:
    """``total`` episodes over ``n_cases`` cases as evenly as possible (the first ones get the remainder)."""
    if n_cases <= 0:
        return []
    base, extra = divmod(int(total), n_cases)
    return [base + (1 if i < extra else 0) for i in range(n_cases)]


def plan_demo_jobs(cases: Sequence[Any], n_per_case: int | Sequence[int], seed: int, store: str | Path,
                   settings: DemoSettings | None = None, case_files: Sequence[str] | None = None,
                   stride: int = 1000) -> list[DemoJob]:
    """The jobs of a collection: episode ``case_index * stride + rep``, seed :func:`trial_seed`.

    Args:
        cases: SkillCase-like objects (``as_skill_case`` accepts them).
        n_per_case: repetitions per case (one number, or one per case).
        seed: collection seed.
        store: dataset folder.
        settings: recording settings.
        case_files: design file of each case (recorded in the index for augmentation).
        stride: episode-number block per case (must exceed every repetition count).
    """
    from brickcraft.evaluation.skill_cases import as_skill_case

    counts = [int(n_per_case)] * len(cases) if isinstance(n_per_case, (int, np.integer)) else list(n_per_case)
    if len(counts) != len(cases):
        raise ValueError(f"plan_demo_jobs: {len(counts)} counts for {len(cases)} cases")
    if counts and max(counts) > stride:
        raise ValueError(f"plan_demo_jobs: {max(counts)} repetitions of one case exceed the stride {stride}")
    settings = settings or DemoSettings()
    jobs = []
    for i, (case, n) in enumerate(zip(cases, counts)):
        c = as_skill_case(case)
        cf = case_files[i] if case_files is not None else ""
        jobs += [DemoJob(i * stride + k, c, trial_seed(seed, i, k), str(store), cf, settings) for k in range(n)]
    return jobs


def _configs(s: DemoSettings):
    from brickcraft.sim.execute import ExecConfig
    from brickcraft.sim.trial import TrialConfig
    from brickcraft.sim.world import WorldConfig
    from brickcraft.skills.scripted import ScriptedConfig

    trial = TrialConfig() if s.randomize else TrialConfig(
        offset_range_studs=(0, 0), camera_pos_mm=0.0, camera_ang_deg=0.0, light_dir_jitter=0.0,
        ambient_range=(0.6, 0.6), diffuse_range=(0.5, 0.5), distractors=(0, 0), feeder_xy_mm=0.0, feeder_yaw_deg=0.0)
    world = WorldConfig(workspace_size=s.image_size, wrist_size=s.image_size)
    scripted = ScriptedConfig(noise_xy_mm=s.noise_xy_mm, noise_z_mm=s.noise_z_mm, noise_yaw_deg=s.noise_yaw_deg,
                              align_noise_mm=s.align_noise_mm, dart_xy_mm=s.dart_xy_mm)
    return world, trial, scripted, ExecConfig(retries=0, max_cycles=s.max_cycles)


def record_demo(job: DemoJob, store: EpisodeStore | None = None) -> dict:
    """Record one demonstration (or return the existing entry when the store already has it: resume)."""
    from brickcraft.sim.execute import run_skill_trial
    from brickcraft.sim.trial import build_world, make_trial
    from brickcraft.skills.scripted import ScriptedExpert

    s = job.settings
    store = store or EpisodeStore.create(job.store, (s.image_size, s.image_size), recording=recording_settings(s))
    done = store.entry(job.episode)
    if done is not None:
        if done.get("case") != job.case.name or int(done.get("seed", -1)) != job.seed:
            raise StoreError(f"{store.root}: episode {job.episode} holds case {done.get('case')!r} seed "
                             f"{done.get('seed')}, this collection wants {job.case.name!r} seed {job.seed}; "
                             f"the store was made with another plan (use another out dir)")
        return {**done, "resumed": True}
    world_cfg, trial_cfg, scripted_cfg, exec_cfg = _configs(s)
    step = job.case.plan_step()
    t0 = time.perf_counter()
    world = build_world(make_trial(step.after, job.seed, trial_cfg), world_cfg)
    rec = EpisodeRecorder()
    try:
        policy = RecordingPolicy(ScriptedExpert(scripted_cfg, job.seed), rec, masks=s.masks)
        r = run_skill_trial(world, step, policy, exec_cfg, job.seed, job.case.name, job.case.skill, job.case.split)
    finally:
        world.close()
    wall = time.perf_counter() - t0
    if len(rec) == 0:
        raise RuntimeError(f"demo {job.episode} ({job.case.name}, seed {job.seed}): the expert ran no cycle "
                           f"(failure {r.failure})")
    tau = step.tau.paper()
    info = {"case": job.case.name, "case_file": job.case_file, "structure": job.case.base.name,
            "ref_id": step.ref.id if step.ref is not None else None, "target_id": step.tgt.id,
            "skill": job.case.skill, "split": job.case.split, "seed": job.seed, "success": bool(r.success),
            "failure": r.failure, "cycles": int(r.cycles), "wall_s": round(wall, 3)}
    return rec.finalize(store, job.episode, tau, info)


def collect_demos(store: EpisodeStore | str | Path, cases: Sequence[Any], n_per_case: int | Sequence[int],
                  seed: int = 0, settings: DemoSettings | None = None, case_files: Sequence[str] | None = None,
                  progress: Callable[[Iterable], Iterable] | None = None) -> list[dict]:
    """Record ``n_per_case`` demonstrations of every case in this process, skipping episodes already stored.

    Returns the index entries in job order (resumed ones carry ``"resumed": True``).

    Raises:
        StoreError: the store was recorded with other settings (every differing key named), before anything
            is recorded.
    """
    settings = settings or DemoSettings()
    if not isinstance(store, EpisodeStore):
        store = EpisodeStore.create(store, (settings.image_size, settings.image_size),
                                    creator={"settings": asdict(settings), "seed": seed},
                                    recording=recording_settings(settings))
    else:
        store.check_recording(recording_settings(settings))
    store.clean_temp()
    jobs = plan_demo_jobs(cases, n_per_case, seed, store.root, settings, case_files)
    it = progress(jobs) if progress is not None else jobs
    return [record_demo(j, store) for j in it]


def seen_cases(eval_dir: str | Path = "designs/eval", skills: Iterable[str] | None = None,
               split: str = "seen") -> list[tuple[Any, str]]:
    """(SkillCase, design file) of the evaluation set's ``split`` structures, in ``index.yaml`` order."""
    import yaml

    from brickcraft.evaluation.skill_cases import as_skill_case
    from brickcraft.reasoning.evalset import load_eval_case

    d = Path(eval_dir)
    idx = d / "index.yaml"
    if not idx.exists():
        raise FileNotFoundError(f"{idx}: no evaluation-set index (scripts/make_eval_set.py writes it)")
    rows = yaml.safe_load(idx.read_text())["cases"]
    want = None if skills is None else set(skills)
    out = []
    for row in rows:
        if row["split"] != split or (want is not None and row["skill"] not in want):
            continue
        out.append((as_skill_case(load_eval_case(d / row["file"])), str(d / row["file"])))
    if not out:
        raise ValueError(f"{idx}: no {split!r} cases for skills {sorted(want) if want else 'any'}")
    return out

