"""Engine adapters of the evaluation: skill-trial and long-horizon aggregation with reports and charts, the
pick evaluation."""

from __future__ import annotations

from dataclasses import dataclass

from brickcraft.atomic import atomic_write_text
from brickcraft.engine.stage import Stage, register
from brickcraft.evaluation.completion import skill_trial_metrics
from brickcraft.evaluation.report import (completion_by_design, completion_report_markdown, plot_completion_bars,
                                          plot_skill_bars, skill_report_markdown)
from brickcraft.paths import resolve_repo_path


@dataclass
class _ChartConfig:
    chart: bool = True


class _AggregateStage(Stage):
    """Shared shape of the aggregation stages: metrics from a list, a markdown report and a bar chart.

    Subclasses set ``what`` (the input port), ``report``/``chart_file`` (file names), ``title`` and the three
    plain functions ``aggregate``, ``markdown`` and ``plot``.
    """

    version = "2"
    outputs = {"metrics": dict}
    optional_inputs = frozenset({"label"})
    cacheable = False
    Config = _ChartConfig
    what = report = chart_file = title = ""

    def _run(self, ctx, items, label):
        if not items:
            raise ValueError(f"{self.name}: no {self.what} to aggregate")
        m = type(self).aggregate(items)
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / self.report, type(self).markdown(m, items, label or ""))
            if self.config.chart:
                title = f"{self.title} — {label}" if label else self.title
                type(self).plot(m, run_dir / self.chart_file, title)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"metrics": m}


@register("eval.skill_metrics")
class SkillMetricsStage(_AggregateStage):
    """Aggregate SkillTrialResults: ``success_rate``, ``success_rate/<skill>[/<seen|unseen>]``, ``trials``,
    ``failures/<class>``; writes ``skill_report.md`` and ``skill_success.png`` (per skill, seen vs unseen).
    The optional ``label`` input (``eval.policy_spec.label``) names the policy in the report and chart titles."""

    inputs = {"results": list, "label": str}
    what, report, chart_file, title = "trial results", "skill_report.md", "skill_success.png", "Single-step success"
    aggregate, markdown, plot = staticmethod(skill_trial_metrics), staticmethod(skill_report_markdown), \
        staticmethod(plot_skill_bars)

    def run(self, ctx, results, label=None):
        return self._run(ctx, results, label)


@register("eval.completion_metrics")
class CompletionMetricsStage(_AggregateStage):
    """Aggregate EpisodeResults per design (mean +- std completion, failures by class); writes
    ``completion_report.md`` and ``completion.png`` (optional ``label`` input: the policy, in the titles)."""

    inputs = {"episodes": list, "label": str}
    what, report, chart_file, title = "episodes", "completion_report.md", "completion.png", "Long-horizon completion"
    aggregate, markdown, plot = staticmethod(completion_by_design), staticmethod(completion_report_markdown), \
        staticmethod(plot_completion_bars)

    def run(self, ctx, episodes, label=None):
        return self._run(ctx, episodes, label)


# -- policy-agnostic evaluation: the recipe's `policy` group as a picklable spec -----------------------------------
import dataclasses as _dc  # noqa: E402
import tempfile as _tempfile  # noqa: E402
from pathlib import Path as _Path  # noqa: E402
from typing import Any  # noqa: E402

from brickcraft.evaluation.pick_eval import (PickTrialResult, PickTrialSpec, pick_report_markdown,  # noqa: E402
                                             pick_summary, plot_pick_errors, run_pick_trial)
from brickcraft.evaluation.policies import PolicySpec, policy_label, trial_policy  # noqa: E402
from brickcraft.execution.episode import EpisodeResult  # noqa: E402
from brickcraft.execution.jobs import run_job  # noqa: E402
from brickcraft.perception.pipeline import PerceptionConfig  # noqa: E402
from brickcraft.skills.oracle_pick import OraclePickConfig  # noqa: E402
from brickcraft.skills.pixel_pick import PixelPickConfig  # noqa: E402


def _policy_stage_class(name: str) -> type[Stage]:
    from brickcraft.engine.errors import did_you_mean
    from brickcraft.engine import registry

    reg = registry()
    cls = reg.get(name)
    if cls is None:
        known = sorted(k for k, c in reg.items() if "policy" in c.outputs)
        raise ValueError(f"unknown policy stage {name!r}{did_you_mean(name, known)}; policy stages: "
                         f"{', '.join(known)}")
    if "policy" not in cls.outputs:
        raise ValueError(f"stage {name!r} has no 'policy' output (outputs: {', '.join(cls.outputs) or 'none'})")
    return cls


def resolve_policy_spec(policy: dict | None, overlay: str = "") -> PolicySpec:
    """A validated :class:`PolicySpec` from a ``policy`` group selection (``_stage_`` + config keys).

    ``overlay`` (the recipe's ``overlay`` group, ``overlay.dim`` / ``overlay.bbox``) is applied to policies whose
    config has an ``overlay`` field. Raises ValueError naming every unknown key / bad type (the engine reports it
    at validation, before anything runs).
    """
    from brickcraft.engine.validate import build_config

    values = dict(policy or {})
    stage = str(values.pop("_stage_", "") or "policy.scripted")
    cls = _policy_stage_class(stage)
    if overlay and "overlay" in cls.config_fields():
        values["overlay"] = str(overlay).removeprefix("overlay.")
    errors: list = []
    cfg = build_config(cls, values, "policy", errors)
    if errors or cfg is None:
        raise ValueError("; ".join(f"policy.{e.where.removeprefix('config.')}: {e.message}" for e in errors)
                         or f"invalid config for policy stage {stage!r}")
    config = _dc.asdict(cfg)
    return PolicySpec(stage, config, policy_label(stage, config))


def build_policy(spec: PolicySpec, seed: int = 0, log: Any = None) -> Any:
    """Run the spec's policy stage once (e.g. load the checkpoint) and return its ``policy`` output."""
    from brickcraft.engine.context import make_context

    cls = _policy_stage_class(spec.stage)
    ctx = make_context(f"policy.{spec.stage}", seed=seed,
                       run_dir=_Path(_tempfile.gettempdir()) / "brickcraft_eval_policy")
    out = cls(cls.Config(**spec.config)).run(ctx)
    if log is not None:
        log.info("built policy %s (%s)", spec.label, type(out["policy"]).__name__)
    return out["policy"]


@_dc.dataclass
class PolicySpecConfig:
    """``policy``: the selected ``policy`` group (``${policy}``: ``_stage_`` + its keys); ``overlay``: the
    ``overlay`` group's stage name (``${overlay._stage_}``) for policies with an ``overlay`` field, "" = keep.
    Checked when the config is built (at recipe validation): unknown keys and bad types are errors."""

    policy: dict = _dc.field(default_factory=dict)
    overlay: str = ""

    def __post_init__(self) -> None:
        resolve_policy_spec(self.policy, self.overlay)


@register("eval.policy_spec")
class PolicySpecStage(Stage):
    """The recipe's policy selection as a picklable :class:`PolicySpec` (+ its report label). The policy is built
    once here too, so a missing or mismatched checkpoint fails before the first trial."""

    version = "1"
    inputs = {}
    outputs = {"spec": PolicySpec, "label": str}
    cacheable = False
    Config = PolicySpecConfig
    input_files = {"policy.checkpoint": "file"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> _Path:
        """As given when it exists, else relative to the repository root (as the policy stages look)."""
        return resolve_repo_path(value)

    def run(self, ctx):
        spec = resolve_policy_spec(self.config.policy, self.config.overlay)
        build_policy(spec, int(getattr(ctx, "seed", 0)), getattr(ctx, "log", None))  # fail fast
        return {"spec": spec, "label": spec.label}


class _PolicyTrialStage(Stage):
    """Shared: keeps the policy built from the last spec (once per stage instance, i.e. per worker)."""

    version = "1"
    optional_inputs = frozenset({"policy"})
    cacheable = False

    @_dc.dataclass
    class Config:
        pass

    def __init__(self, config: Any = None) -> None:
        super().__init__(config)
        self._built: tuple[tuple, Any] | None = None

    def _policy_for(self, ctx: Any, spec: Any, policy: PolicySpec | None) -> Any:
        if policy is None:  # run_job's default: the scripted expert with the job's own config and seed
            return None
        if self._built is None or self._built[0] != policy.key():
            self._built = (policy.key(), build_policy(policy, 0, getattr(ctx, "log", None)))
        return trial_policy(self._built[1], spec.seed)


@register("eval.skill_trial")
class PolicySkillTrialStage(_PolicyTrialStage):
    """One single-step trial (``sim.skill_cases`` spec) with the policy of ``policy`` (default: the scripted
    expert with the spec's config) in its own fresh world (:func:`~brickcraft.execution.jobs.run_job`):
    spec -> SkillTrialResult."""

    inputs = {"spec": Any, "policy": PolicySpec}
    outputs = {"result": Any}

    def run(self, ctx, spec, policy=None):
        return {"result": run_job(spec, self._policy_for(ctx, spec, policy))}


@register("eval.episode")
class PolicyEpisodeStage(_PolicyTrialStage):
    """One long-horizon episode (``sim.episode_cases`` spec) with the policy of ``policy`` (default: scripted).

    With ``perception`` (a ``perception.pipeline`` config) the episode runs that pipeline: it grounds and tracks
    every step, and its visual post-condition decides the retries (ground truth only judges; each step's
    ``checks`` records both verdicts). Without it, a manual-reading policy gets the pipeline of its own settings
    and ground truth decides the retries.
    """

    version = "2"  # 2: optional perception input (pixels decide the retries)
    inputs = {"spec": Any, "policy": PolicySpec, "perception": PerceptionConfig}
    optional_inputs = frozenset({"policy", "perception"})
    outputs = {"episode": EpisodeResult}

    def run(self, ctx, spec, policy=None, perception=None):
        pol = self._policy_for(ctx, spec, policy)
        if perception is None:
            return {"episode": run_job(spec, pol)}
        from brickcraft.perception.pipeline import PerceptionPipeline

        pp = PerceptionPipeline(perception, sheets_dir=None)
        try:
            return {"episode": run_job(spec, pol, perception=pp)}
        finally:
            pp.close()


# -- EigenCAM figures ------------------------------------------------------------------------------------------------
@register("eval.eigencam")
class EigenCAMStage(Stage):
    """EigenCAM heatmaps of the workspace encoder of a BrickCraft and a GI-DP checkpoint (and any ``others``) on
    the same frames, side by side: writes ``eigencam.png`` (rows: frame, then one per policy) and
    ``eigencam.npz`` (``raw``, ``manual``, ``heat_<label>``). Frames: ``store`` (an episode store) or, when empty,
    a freshly run scripted trial of ``case`` from ``cases_dir`` (seeded by the run seed)."""

    version = "1"
    inputs = {}
    outputs = {"figure": str}
    cacheable = False
    input_files = {"brickcraft": "file", "gi_dp": "file", "others": "file", "store": "dir", "cases_dir": "dir"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> _Path:
        """Checkpoints as given or under the repository root; the store and cases folder as given."""
        return _Path(value) if key in ("store", "cases_dir") else resolve_repo_path(value)

    @_dc.dataclass
    class Config:
        brickcraft: str = ""       # BrickCraft checkpoint (.pt); "" = leave the row out
        gi_dp: str = ""            # GI-DP checkpoint (.pt); "" = leave the row out
        others: dict = _dc.field(default_factory=dict)  # more rows: label -> checkpoint (e.g. bbox ablation)
        store: str = ""            # episode store folder; "" = fresh scripted frames
        episode: int = -1          # store episode (-1 = the first finished one)
        overlay: str = "dim"       # situated-manual style BrickCraft sees (dim | bbox; overlay.* accepted)
        frames: int = 4            # frames per row, evenly spaced over the episode / trial
        cases_dir: str = "designs/eval"
        case: str = ""             # fresh frames: case name (e.g. stack_seen_00); "" = the first case
        image_size: int = 96       # fresh frames: render size

    def _frames(self, ctx):
        from brickcraft.evaluation.eigencam import scripted_frames, store_frames

        c = self.config
        overlay = c.overlay.removeprefix("overlay.")
        if c.store:
            return store_frames(c.store, c.frames, c.episode, overlay)
        from brickcraft.reasoning.evalset import load_eval_case
        from brickcraft.execution.jobs import SimConfig, skill_trial_specs

        d = _Path(c.cases_dir)
        files = sorted(p for p in d.glob("*.yaml") if p.name != "index.yaml") if d.is_dir() else []
        if not files:
            raise FileNotFoundError(f"eval.eigencam: no evaluation cases (*.yaml) in {c.cases_dir!r}")
        cases = [load_eval_case(p) for p in files]
        if c.case:
            cases = [x for x in cases if x.name == c.case or _Path(str(x.name)).name == c.case]
            if not cases:
                raise ValueError(f"eval.eigencam: no case named {c.case!r} in {c.cases_dir!r}")
        job = skill_trial_specs(cases[:1], SimConfig(image_size=c.image_size), 1, int(getattr(ctx, "seed", 0)),
                                 start="staging")[0]
        return scripted_frames(job, c.frames, overlay)

    def run(self, ctx):
        from brickcraft.atomic import atomic_savez
        from brickcraft.evaluation.eigencam import eigencam_maps, plot_eigencam_grid, policy_inputs
        from brickcraft.skills.diffusion import load_checkpoint

        c = self.config
        ckpts = {k: v for k, v in (("BrickCraft", c.brickcraft), ("GI-DP", c.gi_dp)) if v}
        ckpts.update({str(k): str(v) for k, v in (c.others or {}).items()})
        if not ckpts:
            raise ValueError("eval.eigencam: no checkpoint given (set brickcraft=... and/or gi_dp=...)")
        paths = {label: resolve_repo_path(path) for label, path in ckpts.items()}
        for label, p in paths.items():
            if not p.is_file():
                raise FileNotFoundError(f"eval.eigencam: no checkpoint for {label!r} at {ckpts[label]!r}")
        frames = self._frames(ctx)
        rows, arrays = [], {"raw": frames.raw}
        if frames.manual is not None:
            arrays["manual"] = frames.manual
        for label, p in paths.items():
            policy = load_checkpoint(p)
            inputs = policy_inputs(policy, frames)
            heat = eigencam_maps(policy, inputs)
            rows.append((f"{label}\n({policy.config.variant})", inputs, heat))
            arrays[f"heat_{label}"] = heat
        run_dir = _Path(getattr(ctx, "run_dir", "."))
        fig = plot_eigencam_grid(frames, rows, run_dir / "eigencam.png")
        atomic_savez(run_dir / "eigencam.npz", **arrays)
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("EigenCAM of %s on %d frames (%s): %s", ", ".join(ckpts), len(frames.raw), frames.source, fig)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics({"eigencam/frames": len(frames.raw), "eigencam/policies": len(rows)})
        return {"figure": str(fig)}


# -- the method beside its controls, on the same trials ---------------------------------------------------------------
@_dc.dataclass
class PolicySpecsConfig:
    """``policies``: label -> a ``policy`` group selection (``_stage_`` + keys), the method first (its row is the
    one every control is compared with); ``select``: the labels to run, in this order ([] = all, in the order of
    ``policies``); ``overlay``: as :class:`PolicySpecConfig`. Each selected entry is checked when the config is
    built (unknown keys, bad types), naming its label."""

    policies: dict = _dc.field(default_factory=dict)
    select: list = _dc.field(default_factory=list)
    overlay: str = ""

    def __post_init__(self) -> None:
        if not self.policies:
            raise ValueError("eval.policy_specs: no policies given (policies: {label: {_stage_: ...}})")
        # a bare `null` on the command line arrives as None: the null control's label
        self.select = ["null" if x is None else str(x) for x in (self.select or self.policies)]
        bad = [x for x in self.select if x not in self.policies]
        if bad:
            raise ValueError(f"eval.policy_specs: select names unknown label(s) {bad}; labels: {list(self.policies)}")
        if len(set(self.select)) != len(self.select):
            raise ValueError(f"eval.policy_specs: select repeats a label: {self.select}")
        for label in self.select:
            p = self.policies[label]
            try:
                resolve_policy_spec(dict(p or {}), self.overlay)
            except ValueError as exc:
                raise ValueError(f"policies.{label}: {exc}") from None


@register("eval.policy_specs")
class PolicySpecsStage(Stage):
    """Several policy selections as picklable :class:`PolicySpec` s with their labels (the method first); each is
    built once here, so a missing checkpoint fails before the first trial."""

    version = "1"
    inputs = {}
    outputs = {"specs": list, "labels": list}
    cacheable = False
    Config = PolicySpecsConfig

    def run(self, ctx):
        labels = list(self.config.select)
        specs = [resolve_policy_spec(dict(self.config.policies[k] or {}), self.config.overlay) for k in labels]
        for spec in specs:
            build_policy(spec, int(getattr(ctx, "seed", 0)), getattr(ctx, "log", None))  # fail fast
        return {"specs": specs, "labels": labels}


@register("eval.compare_controls")
class CompareControlsStage(Stage):
    """The method (first run) beside every control on the same trials: rates ± SE, paired differences ± SE and
    failure classes (:mod:`brickcraft.evaluation.controls`); writes ``controls_report.md``, ``controls.png`` and
    ``trials.jsonl`` (one row per trial and policy)."""

    version = "1"
    inputs = {"results": list, "labels": list}
    outputs = {"metrics": dict}
    cacheable = False

    @_dc.dataclass
    class Config:
        title: str = "Single-step success, method and controls"

    def run(self, ctx, results, labels):
        import json

        from brickcraft.evaluation.controls import (compare_controls, controls_markdown, failure_counts,
                                                    plot_controls, trial_rows)

        m = compare_controls(results, labels)
        m.update(failure_counts(results, labels))
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "trials.jsonl",
                              "".join(json.dumps(r, sort_keys=True) + "\n" for r in trial_rows(results, labels)))
            atomic_write_text(run_dir / "controls_report.md", controls_markdown(m, labels, self.config.title))
            plot_controls(m, labels, run_dir / "controls.png", self.config.title)
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"metrics": m}


# -- the pick evaluation (issue #16) ---------------------------------------------------------------------------
@register("eval.pick_cases")
class PickCasesStage(Stage):
    """``trials`` seeded pick-trial specs (seeds ``1000 * seed + i``; the run's ``seed``)."""

    version = "1"
    outputs = {"specs": list}

    @_dc.dataclass
    class Config:
        trials: int = 200
        min_bricks: int = 5
        max_bricks: int = 10

    def run(self, ctx):
        c = self.config
        if c.trials < 1 or not 1 <= c.min_bricks <= c.max_bricks:
            raise ValueError(f"eval.pick_cases: need trials >= 1 and 1 <= min_bricks <= max_bricks, got "
                             f"trials={c.trials} min_bricks={c.min_bricks} max_bricks={c.max_bricks}")
        base = 1000 * int(getattr(ctx, "seed", 0))
        return {"specs": [PickTrialSpec(base + i, (int(c.min_bricks), int(c.max_bricks))) for i in range(c.trials)]}


@register("eval.pick_trial")
class PickTrialStage(Stage):
    """One judged pick trial (:func:`~brickcraft.evaluation.pick_eval.run_pick_trial`); the pick config's kind
    chooses the skill -- ``pick.pixels`` (with ``variant``: the method or a control) or ``pick.oracle``
    (privileged)."""

    version = "1"
    inputs = {"spec": PickTrialSpec, "pick": PixelPickConfig}
    outputs = {"result": PickTrialResult}
    cacheable = False

    @_dc.dataclass
    class Config:
        variant: str = "full"  # full | survey_only (no close look) | null (a random brick): the controls

    def run(self, ctx, spec, pick):
        import cv2

        cv2.setNumThreads(1)  # the localization is timed on one core
        if isinstance(pick, OraclePickConfig):
            return {"result": run_pick_trial(spec, pick, "oracle")}
        mode = "pixels" if self.config.variant == "full" else self.config.variant
        return {"result": run_pick_trial(spec, pick, mode)}


@register("eval.pick_metrics")
class PickMetricsStage(Stage):
    """The pixel pick beside its oracle and controls on the same seeds: metrics ``<mode>/<name>``,
    ``pick_report.md`` and ``pick_errors.png`` (the pixel pick's error histograms)."""

    version = "1"
    inputs = {"pixels": list, "oracle": list, "survey_only": list, "null": list}
    optional_inputs = frozenset({"oracle", "survey_only", "null"})
    outputs = {"metrics": dict}
    cacheable = False

    def run(self, ctx, pixels, oracle=None, survey_only=None, null=None):
        runs = {k: v for k, v in (("pixels", pixels), ("oracle", oracle), ("survey_only", survey_only),
                                  ("null", null)) if v}
        sums = {mode: pick_summary(rs) for mode, rs in runs.items()}
        failed = {m: [f"seed {r.seed}: {r.request}: {r.failure or 'judged failed'}: {r.reason}" for r in rs
                      if not (r.grasped and r.identified)] for m, rs in runs.items() if m in ("pixels", "oracle")}
        m: dict[str, Any] = {f"{mode}/{k}": v for mode, s in sums.items() for k, v in s.items()}
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "pick_report.md", pick_report_markdown(sums, failed))
            plot_pick_errors(pixels, run_dir / "pick_errors.png")
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"metrics": m}


# -- the tier evaluation (issue #17) ------------------------------------------------------------------------------
from brickcraft.evaluation.tiers_eval import (design_paths, plan_designs, plot_tiers, tier_metrics,  # noqa: E402
                                              tier_report_markdown)
from brickcraft.execution.jobs import SimConfig, episode_specs  # noqa: E402
from brickcraft.skills.pick import PickConfig  # noqa: E402


@register("eval.tier_cases")
class TierCasesStage(Stage):
    """Plan every design of ``designs`` (files or folders) with ``planner`` (PlannerConfig keys); the planned ones
    become episode specs (x ``seeds``, the sim keys as ``sim.episode_cases``), the unplanned ones stay in
    ``designs`` with the planner's reason."""

    version = "1"
    inputs = {"pick": PickConfig}
    optional_inputs = frozenset({"pick"})
    outputs = {"specs": list, "designs": list}
    cacheable = False

    @_dc.dataclass
    class Config(SimConfig):
        designs: list = _dc.field(default_factory=lambda: ["designs/tiers/tier1", "designs/tiers/tier2",
                                                           "designs/tiers/tier3", "designs/tiers/tier4"])
        seeds: int = 1
        planner: dict = _dc.field(default_factory=lambda: {"skills": "reach"})

    def run(self, ctx, pick=None):
        from brickcraft.reasoning.config import PlannerConfig

        c = self.config
        cfg = PlannerConfig.from_mapping(dict(c.planner))
        designs = plan_designs(design_paths(list(c.designs), resolve_repo_path), cfg)
        plans = [d.plan for d in designs if d.planned]
        specs = episode_specs(plans, c, c.seeds, int(getattr(ctx, "seed", 0)), pick)
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("tier cases: %d designs, %d planned, %d episodes", len(designs), len(plans), len(specs))
        for d in designs:  # the plans travel in the specs; the records keep what the report needs
            d.plan = True if d.planned else None
        return {"specs": specs, "designs": designs}


@register("eval.tier_metrics")
class TierMetricsStage(Stage):
    """Per tier: planning success, full-build success, completion, failure classes; writes ``tier_report.md`` and
    ``tiers.png``."""

    version = "1"
    inputs = {"designs": list, "episodes": list, "label": str}
    optional_inputs = frozenset({"label"})
    outputs = {"metrics": dict}
    cacheable = False

    def run(self, ctx, designs, episodes, label=None):
        m = tier_metrics(designs, episodes)
        run_dir = getattr(ctx, "run_dir", None)
        if run_dir is not None:
            atomic_write_text(run_dir / "tier_report.md", tier_report_markdown(m, designs, label or ""))
            plot_tiers(m, run_dir / "tiers.png", f"Tier evaluation — {label}" if label else "Tier evaluation")
        if hasattr(ctx, "add_metrics"):
            ctx.add_metrics(m)
        return {"metrics": m}
