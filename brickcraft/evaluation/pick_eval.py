"""The pick evaluation of issue #16: seeded pick trials from randomized pick areas, judged by ground truth.

One trial (:func:`run_pick_trial`): a fresh world whose pick area holds ``n_bricks`` bricks (2x2 and 2x4, colours
from :data:`EVAL_COLORS`) scattered from the trial seed, the light drawn from the trial ranges, the pick-area camera
jittered (5 mm, 2 deg); the pick is asked for one of them by type and colour (every request can be met: the brick
is there, upright, reachable and graspable by the layout's construction). The judge reads the simulator *after*
the skill's decisions, never feeding it:

* **identified**: the brick whose estimate the skill grasped by has the requested type and colour;
* **position / yaw error**: that estimate against the brick's true pose when it was made (:class:`JudgingArm`
  snapshots the area's true poses whenever the survey or the close-look view is rendered); yaw modulo the
  footprint's symmetry;
* **grasp success**: the hand holds a brick of the requested type and colour, upright (tilt <= 10 deg), lifted;
* **localization time**: the detections' compute time (survey and close look; rendering excluded).

:func:`pick_summary` aggregates a list of trial records (median, 95th percentile), :func:`pick_report_markdown`
and :func:`plot_pick_errors` show the pixel pick beside the oracle measured on the same seeds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from brickcraft.execution.context import calibration
from brickcraft.execution.picking import WorldArm
from brickcraft.sim.camera import Lighting
from brickcraft.sim.config import WorldConfig
from brickcraft.sim.geometry import quat_yaw_rad
from brickcraft.sim.pick_area import PickAreaConfig, draw_layout, setup_pick_area
from brickcraft.sim.trial import TrialConfig
from brickcraft.skills.oracle_pick import OraclePick, OraclePickConfig
from brickcraft.skills.pick_controls import make_pick
from brickcraft.skills.pixel_pick import PixelPickConfig

#: colours of the evaluation's bricks (the castle's greys among them)
EVAL_COLORS = ("red", "blue", "yellow", "green", "white", "orange", "light_grey", "dark_grey")
TYPES = ("duplo_2x2", "duplo_2x4")
#: the trial modes: the method, its privileged upper bound, its ablation and its null control
MODES = ("pixels", "oracle", "survey_only", "null")


@dataclass
class PickTrialSpec:
    """One seeded pick trial: the seed draws the layout, the light, the camera jitter and the request."""

    seed: int
    n_bricks: tuple[int, int] = (5, 10)
    world: WorldConfig = field(default_factory=WorldConfig)
    area: PickAreaConfig = field(default_factory=lambda: PickAreaConfig(spares=0))


@dataclass
class PickTrialResult:
    """One judged pick trial (errors None when the skill made no estimate; times in seconds)."""

    seed: int
    mode: str
    request: str
    n_bricks: int
    ok: bool
    identified: bool
    grasped: bool
    pos_err_m: float | None
    yaw_err_deg: float | None
    failure: str | None
    reason: str
    localize_s: list[float] = field(default_factory=list)
    look_s: list[float] = field(default_factory=list)
    grasps: int = 0
    cycles: int = 0
    #: the close look's brick mask against the brick's pixels in the segmentation buffer (the detector keeps only
    #: pixels over 12 mm above the table, so the lower sides are missing by design)
    mask_iou: float | None = None
    mask_recall: float | None = None


class JudgingArm(WorldArm):
    """:class:`WorldArm` that also snapshots the area's true poses whenever the survey or the close-look view is
    rendered (for the judge only: the skill gets the observation, never the snapshot)."""

    def __init__(self, world: Any) -> None:
        super().__init__(world)
        self.world = world
        self.snapshot: dict[int, tuple[np.ndarray, float]] = {}
        self.seg: np.ndarray | None = None  # the segmentation buffer of the last close look (the judge's labels)

    def observe(self, views):
        if "wrist_hi" in views or "pick" in views:
            self.snapshot = self._truth()
        if "wrist_hi" in views:
            self.seg = self.world.render("wrist_hi").seg
        return super().observe(views)

    def _truth(self) -> dict[int, tuple[np.ndarray, float]]:
        out = {}
        for bid in self.world.pick_area.ids:
            body = self.world.bodies.get(bid)
            if body is not None:
                pos, q = self.world.brick_pose(bid)
                out[body] = (np.asarray(pos), quat_yaw_rad(q))
        return out


def _lighting(rng: np.random.Generator, cfg: TrialConfig) -> Lighting:
    d = np.array(Lighting().direction) + rng.uniform(-cfg.light_dir_jitter, cfg.light_dir_jitter, 3)
    return Lighting(direction=tuple(float(v) for v in d), ambient=float(rng.uniform(*cfg.ambient_range)),
                    diffuse=float(rng.uniform(*cfg.diffuse_range)))


def run_pick_trial(spec: PickTrialSpec, cfg: PixelPickConfig, mode: str = "pixels") -> PickTrialResult:
    """Run and judge one pick trial: ``mode`` ``pixels`` (the pick from pixels), ``oracle`` (its privileged upper
    bound), ``survey_only`` or ``null`` (its controls, :mod:`brickcraft.skills.pick_controls`)."""
    from brickcraft.sim.world import World

    rng = np.random.default_rng([int(spec.seed), 160])
    n = int(rng.integers(spec.n_bricks[0], spec.n_bricks[1] + 1))
    needed = [(str(rng.choice(TYPES, p=[0.7, 0.3])), str(rng.choice(EVAL_COLORS))) for _ in range(n)]
    items = draw_layout(needed, spec.seed, spec.area)
    want = items[int(rng.integers(len(items)))]
    world = World(spec.world)
    try:
        world.lighting = _lighting(rng, TrialConfig())
        setup_pick_area(world, items, spec.area, spec.seed)
        calib = calibration(world)
        arm = JudgingArm(world)
        if mode == "oracle":
            from brickcraft.sim.privileged import PrivilegeLog

            skill = OraclePick(OraclePickConfig(**{k: getattr(cfg, k) for k in cfg.__dataclass_fields__}), calib,
                               PrivilegeLog(world).handle("pick.oracle"))
        elif mode in MODES:
            skill = make_pick("full" if mode == "pixels" else mode, cfg, calib, spec.seed)
        else:
            raise ValueError(f"pick trial mode must be one of {', '.join(MODES)}, got {mode!r}")
        if mode == "oracle":
            arm.snapshot = arm._truth()
        out = skill.run(arm, want.type, want.color)
        identified, pos_err, yaw_err, iou, recall = False, None, None, None, None
        if out.estimate is not None and arm.snapshot:
            body, (pos, yaw) = min(arm.snapshot.items(),
                                   key=lambda kv: float(np.hypot(*(kv[1][0][:2] - out.estimate.pos_m[:2]))))
            b = world.brick_of[body]
            identified = b.type.name == want.type and b.color == want.color
            period = math.pi / 2 if b.type.length == b.type.width else math.pi
            pos_err = float(np.hypot(*(pos[:2] - out.estimate.pos_m[:2])))
            yaw_err = math.degrees(abs((out.estimate.yaw_rad - yaw + period / 2) % period - period / 2))
            if arm.seg is not None and out.estimate.mask.shape == arm.seg.shape:
                iou, recall = _mask_scores(out.estimate.mask, arm.seg == body)
        grasped = False
        if world.held is not None:
            b = world.brick_of[world.held]
            pos, q = world.p.getBasePositionAndOrientation(world.held, physicsClientId=world.cid)
            up = float(np.asarray(world.p.getMatrixFromQuaternion(q)).reshape(3, 3)[2, 2])
            grasped = (b.type.name == want.type and b.color == want.color and up >= math.cos(math.radians(10.0))
                       and pos[2] > b.type.height_m / 2 + 0.03)
        return PickTrialResult(spec.seed, mode, f"{want.color} {want.type}", len(items), bool(out.ok), identified,
                               grasped, pos_err, yaw_err, out.failure, out.reason, list(out.localize_s),
                               list(out.look_s), out.grasps, out.cycles, iou, recall)
    finally:
        world.close()


def _mask_scores(mask: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    """(IoU, recall) of a detected brick mask against the brick's pixels in the segmentation buffer."""
    inter = float((mask & truth).sum())
    union = float((mask | truth).sum())
    return (inter / union if union else 0.0), inter / max(1.0, float(truth.sum()))


def _q(values: list[float], q: float) -> float | None:
    return float(np.quantile(values, q)) if values else None


def pick_summary(results: list[PickTrialResult]) -> dict[str, float]:
    """Rates and error statistics of one mode's trials (errors in mm and deg, times in ms)."""
    if not results:
        raise ValueError("pick summary: no trial results")
    pos = [r.pos_err_m * 1000 for r in results if r.pos_err_m is not None]
    yaw = [r.yaw_err_deg for r in results if r.yaw_err_deg is not None]
    loc = [t * 1000 for r in results for t in r.localize_s]
    look = [t * 1000 for r in results for t in r.look_s]
    n = len(results)
    out = {"trials": n, "identification_rate": sum(r.identified for r in results) / n,
           "grasp_success_rate": sum(r.grasped for r in results) / n,
           "postcondition_agreement": sum(r.ok == r.grasped for r in results) / n,
           "grasps_per_trial": sum(r.grasps for r in results) / n}
    iou = [r.mask_iou for r in results if r.mask_iou is not None]
    rec = [r.mask_recall for r in results if r.mask_recall is not None]
    for name, vals in (("pos_err_mm", pos), ("yaw_err_deg", yaw), ("localize_ms", loc), ("look_ms", look),
                       ("mask_iou", iou), ("mask_recall", rec)):
        if vals:
            out[f"{name}/median"] = float(np.median(vals))
            out[f"{name}/p95"] = _q(vals, 0.95)
    for cls in sorted({r.failure for r in results if r.failure}):
        out[f"failures/{cls}"] = sum(r.failure == cls for r in results)
    return out


def pick_report_markdown(summaries: dict[str, dict[str, float]], failures: dict[str, list[str]] | None = None) -> str:
    """A markdown table of the modes side by side (pixels first), with the issue's targets."""
    rows = [("identification", "identification_rate", "{:.1%}", "100 %"),
            ("position error median (mm)", "pos_err_mm/median", "{:.2f}", "<= 1.5"),
            ("position error p95 (mm)", "pos_err_mm/p95", "{:.2f}", "<= 4"),
            ("yaw error median (deg)", "yaw_err_deg/median", "{:.2f}", "<= 3"),
            ("yaw error p95 (deg)", "yaw_err_deg/p95", "{:.2f}", ""),
            ("grasp success", "grasp_success_rate", "{:.1%}", ">= 99 %"),
            ("post-condition agrees with truth", "postcondition_agreement", "{:.1%}", ""),
            ("grasps per trial", "grasps_per_trial", "{:.2f}", ""),
            ("localization median (ms, survey + look)", "localize_ms/median", "{:.1f}", "<= 30"),
            ("localization p95 (ms)", "localize_ms/p95", "{:.1f}", ""),
            ("close look median (ms)", "look_ms/median", "{:.1f}", ""),
            ("close-look mask IoU vs seg buffer (median)", "mask_iou/median", "{:.3f}", ""),
            ("close-look mask recall of the brick (median)", "mask_recall/median", "{:.3f}", "")]
    modes = list(summaries)
    lines = ["# Pick from pixels: evaluation", "",
             f"{summaries[modes[0]]['trials']:.0f} seeded trials per mode, the same seeds for each "
             "(randomized layouts of 5-10 bricks, light, pick-area camera jitter). `oracle` reads simulator poses "
             "(PRIVILEGED, the upper bound; its errors are zero by construction); `survey_only` plans the grasp on "
             "the pick-area camera alone (no close look); `null` grasps a random upright brick whatever is asked.",
             "",
             "| metric | " + " | ".join(modes) + " | target |", "|---|" + "---|" * len(modes) + "---|"]
    for label, key, fmt, target in rows:
        vals = [fmt.format(summaries[m][key]) if summaries[m].get(key) is not None else "—" for m in modes]
        lines.append(f"| {label} | " + " | ".join(vals) + f" | {target} |")
    for m in modes:
        for k, v in sorted(summaries[m].items()):
            if k.startswith("failures/"):
                lines.append(f"\n{m}: {k} = {v:.0f}")
    if failures:
        lines += ["", "## Failed trials", ""]
        for m, reasons in failures.items():
            lines += [f"- {m}: {r}" for r in reasons[:20]]
    return "\n".join(lines) + "\n"


def plot_pick_errors(results: list[PickTrialResult], path, title: str = "Pick from pixels: estimate errors") -> None:
    """Histograms of the pixel pick's position and yaw errors (with the targets) to ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    pos = [r.pos_err_m * 1000 for r in results if r.pos_err_m is not None]
    yaw = [r.yaw_err_deg for r in results if r.yaw_err_deg is not None]
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.2))
    ax[0].hist(pos, bins=30, color="#3574b3")
    ax[0].axvline(1.5, color="k", ls="--", lw=1, label="median target 1.5 mm")
    ax[0].axvline(4.0, color="r", ls=":", lw=1, label="p95 target 4 mm")
    ax[0].set_xlabel("position error (mm)")
    ax[0].set_ylabel("trials")
    ax[0].legend(fontsize=7)
    ax[1].hist(yaw, bins=30, color="#e07b39")
    ax[1].axvline(3.0, color="k", ls="--", lw=1, label="median target 3 deg")
    ax[1].set_xlabel("yaw error (deg)")
    ax[1].legend(fontsize=7)
    fig.suptitle(f"{title} ({len(results)} trials)", fontsize=10)
    fig.tight_layout()
    from brickcraft.atomic import atomic_save

    atomic_save(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
