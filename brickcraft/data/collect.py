"""Demonstration collection: the scripted expert on seeded single-step trials, recorded into an EpisodeStore.

Each demonstration is one single-step trial as ``brickcraft.execution.trial.run_skill_trial`` runs it (the base
structure built, the target held at the recording's ``start``: above the target, at a staging pose drawn from
the seed, at a hover near the target, or at the staging pose followed by the coarse approach; the expert placing
it), in a world reset from the trial seed
(placement, camera jitter, light, distractors), with waypoint noise from the same seed. Episode numbers and
seeds depend only on (seed, case order, repetition), so a resumed or parallel collection records the same data.
The recording settings (:func:`recording_settings`) go into the store's ``meta.json``; a collection resumed with
other settings is refused before it records anything.
"""

from __future__ import annotations

import dataclasses
import functools
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterable, Sequence

import numpy as np

from brickcraft.data.recorder import EpisodeRecorder, RecordingPolicy
from brickcraft.data.recording import DemoSettings, recording_settings
from brickcraft.data.store import EpisodeStore, StoreError
from brickcraft.execution.cases import SkillCase, as_skill_case, trial_seed
from brickcraft.execution.jobs import SkillTrialJob, run_job
from brickcraft.execution.step import ExecConfig
from brickcraft.sim.trial import TrialConfig
from brickcraft.sim.world import WorldConfig
from brickcraft.skills.approach import CoarseApproachPolicy
from brickcraft.skills.look import LookApproachPolicy
from brickcraft.skills.scripted import ScriptedConfig, ScriptedExpert


@dataclass
class DemoJob:
    """One demonstration to record: episode number, its case, trial seed and where it goes."""

    episode: int
    case: SkillCase
    seed: int
    store: str
    case_file: str = ""
    settings: DemoSettings = field(default_factory=DemoSettings)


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


def demo_job(job: DemoJob) -> SkillTrialJob:
    """The single-step trial a demonstration records: world, trial and expert configs from its settings."""
    s = job.settings
    world = WorldConfig(workspace_size=s.image_size, wrist_size=s.image_size, hi_factor=s.zoom or 3)
    scripted = ScriptedConfig(noise_xy_mm=s.noise_xy_mm, noise_z_mm=s.noise_z_mm, noise_yaw_deg=s.noise_yaw_deg,
                              align_noise_mm=s.align_noise_mm, dart_xy_mm=s.dart_xy_mm)
    return SkillTrialJob(job.case, job.seed, world, TrialConfig() if s.randomize else TrialConfig.fixed(), scripted,
                         ExecConfig(retries=0, max_cycles=s.max_cycles),
                         start="staging" if s.start in ("coarse", "look") else s.start)


@functools.lru_cache(maxsize=2)
def _takeover_network(checkpoint: str, preset: str) -> Any:
    """The takeover's network, loaded (and checked against its preset) once per process."""
    from brickcraft.skills.learned import LearnedConfig, load_learned_policy

    return load_learned_policy(LearnedConfig(checkpoint=checkpoint, preset=preset, approach="look")).inner.policy


def takeover_cycles(seed: int, max_cycles: int) -> int:
    """How many cycles the learned policy drives before the expert takes over (uniform, from the seed)."""
    return int(np.random.default_rng([int(seed), 7]).integers(0, int(max_cycles) + 1))


def demonstrator(job: DemoJob, trial: SkillTrialJob) -> Any:
    """The scripted expert; for ``start: coarse`` / ``look`` behind the non-learned coarse / look approach (the
    expert from its hover or look pose; :class:`~brickcraft.skills.approach.CoarseApproachPolicy`,
    :class:`~brickcraft.skills.look.LookApproachPolicy`); with ``takeover_checkpoint`` after that checkpoint's
    own first cycles (:class:`~brickcraft.data.takeover.TakeoverPolicy`)."""
    s = job.settings
    if s.takeover_checkpoint:
        from brickcraft.data.takeover import TakeoverPolicy
        from brickcraft.skills.learned import LearnedConfig, LearnedPolicy

        cfg = dataclasses.replace(trial.scripted, recover_clearance_m=s.recover_clearance_m)
        learned = LearnedPolicy(_takeover_network(s.takeover_checkpoint, s.takeover_preset),
                                LearnedConfig(checkpoint=s.takeover_checkpoint, preset=s.takeover_preset,
                                              approach="look", seed=job.seed))
        return LookApproachPolicy(TakeoverPolicy(learned, ScriptedExpert(cfg, job.seed),
                                                 takeover_cycles(job.seed, s.takeover_max_cycles)))
    expert = ScriptedExpert(trial.scripted, job.seed)
    if s.start == "look":
        return LookApproachPolicy(expert)
    return CoarseApproachPolicy(expert) if job.settings.start == "coarse" else expert


def record_demo(job: DemoJob, store: EpisodeStore | None = None) -> dict:
    """Record one demonstration (or return the existing entry when the store already has it: resume).

    When the expert runs no cycle (the approach before it failed: ``start: coarse`` / ``look``), nothing is stored
    and the entry says ``"recorded": False`` with the failure; a rerun tries that episode again."""
    s = job.settings
    store = store or EpisodeStore.create(job.store, (s.image_size, s.image_size), recording=recording_settings(s))
    done = store.entry(job.episode)
    if done is not None:
        if done.get("case") != job.case.name or int(done.get("seed", -1)) != job.seed:
            raise StoreError(f"{store.root}: episode {job.episode} holds case {done.get('case')!r} seed "
                             f"{done.get('seed')}, this collection wants {job.case.name!r} seed {job.seed}; "
                             f"the store was made with another plan (use another out dir)")
        return {**done, "resumed": True}
    trial = demo_job(job)
    step = job.case.plan_step()
    t0 = time.perf_counter()
    rec = EpisodeRecorder()
    demo = demonstrator(job, trial)
    r = run_job(trial, RecordingPolicy(demo, rec, masks=s.masks, zoom=s.zoom, zoom_source=s.zoom_source,
                                       seed=job.seed))
    wall = time.perf_counter() - t0
    tau = step.tau.paper()
    info = {"case": job.case.name, "case_file": job.case_file, "structure": job.case.base.name,
            "ref_id": step.ref.id if step.ref is not None else None, "target_id": step.tgt.id,
            "skill": job.case.skill, "split": job.case.split, "seed": job.seed, "success": bool(r.success),
            "failure": r.failure, "cycles": int(r.cycles), "wall_s": round(wall, 3), "start": s.start,
            "start_to_target_xy_m": r.start_to_target_xy_m}
    if s.takeover_checkpoint:
        inner = demo.inner
        off = inner.offset_mm
        info.update(takeover_cycles=int(inner.learned_cycles), takeover_phase=inner.learned_phase,
                    takeover_offset_mm=None if off is None else round(float(off), 3))
    if len(rec) == 0:
        # the approach before the expert failed (e.g. the look's perception): nothing to learn from, but the
        # collection goes on and the summary counts it as a failed, unrecorded demonstration
        if r.success:
            raise RuntimeError(f"demo {job.episode} ({job.case.name}, seed {job.seed}): a success without one "
                               "recorded cycle")
        return {**info, "episode": job.episode, "tau": tau, "steps": 0, "recorded": False}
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
