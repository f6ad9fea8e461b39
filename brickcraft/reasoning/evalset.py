"""The single-step evaluation set: 3 skills x 16 base structures (8 ``seen``, 8 ``unseen``).

Each base structure is a single row (y = 0) of Duplo 2x2 / 2x4 bricks built forward with the paper's skill set
(so it is itself plannable), plus a next step of the given skill: a 2x2 target placed by that skill's tau on a
named reference, valid under all four criteria. Generated reproducibly from a seed; ``scripts/make_eval_set.py``
writes ``designs/eval/``.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Callable

import numpy as np
import yaml

from brickcraft.bricks.io import atomic_write_text, design_yaml
from brickcraft.bricks.library import get_brick_type
from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.tau import Tau, get_skill_set
from brickcraft.reasoning.config import PlannerConfig, camera_world
from brickcraft.reasoning.generate import placement_ok

SKILLS = ("stack", "stack_offset", "beside")
# the target is a 2x2; the tau depends on the reference's shape
SKILL_TAUS = {
    "stack": {"2x2": (0, 0, 1, 0), "2x4": (0, 0, 1, 0)},
    "stack_offset": {"2x2": (1, 0, 1, 0)},
    "beside": {"2x2": (2, 0, 0, 0), "2x4": (4, 0, 0, 0)},
}
_COLORS = ["red", "yellow", "blue", "green", "orange", "azure", "lime", "white"]


@dataclass(frozen=True)
class EvalCase:
    """One evaluation structure with its next step.

    Attributes:
        name: file stem, e.g. ``stack_seen_03``.
        skill: ``stack``, ``stack_offset`` or ``beside``.
        split: ``seen`` or ``unseen``.
        structure: the base (partial) structure.
        reference_id: id of the reference brick in ``structure``.
        target: the brick the next step places (not in ``structure``).
        tau: its encoding relative to the reference.
    """

    name: str
    skill: str
    split: str
    structure: Structure
    reference_id: str
    target: Brick
    tau: Tau

    def meta(self) -> dict[str, Any]:
        t = self.target
        return {"skill": self.skill, "split": self.split, "tau": self.tau.paper(),
                "next": {"reference": self.reference_id,
                         "target": {"id": t.id, "type": t.type.name, "pos": list(t.pos), "rot": t.rot,
                                    "color": t.color}}}


#: ``press_check(after, target_id) -> bool``: does ``after`` take the insertion press on the target? The
#: simulator supplies one (:class:`brickcraft.sim.press.PressChecker`); reasoning does not depend on the sim.
PressCheck = Callable[[Structure, str], bool]


def _next_ok(s: Structure, ref: Brick, tgt: Brick, cfg: PlannerConfig, skills,
             press_check: PressCheck | None = None) -> bool:
    eye, _ = camera_world(s.with_brick(tgt), cfg)
    if not placement_ok(s, ref, tgt, cfg, skills, eye):
        return False
    return press_check is None or bool(press_check(s.with_brick(tgt), tgt.id))


def _random_row(rng: np.random.Generator, n: int, cfg: PlannerConfig, skills) -> Structure | None:
    """A single-row structure of ``n`` bricks built forward with the paper skill set."""
    t22, t24 = get_brick_type("duplo_2x2"), get_brick_type("duplo_2x4")
    first_t = t24 if rng.random() < 0.3 else t22
    s = Structure((Brick("b1", first_t, (int(rng.integers(0, 5)), 0, 0), 0, _COLORS[0]),), (24, 24), "eval")
    rows = sorted(skills.taus, key=lambda t: (t.paper(), t.ref_shape, t.tgt_shape))
    for _ in range(40 * n):
        if len(s) >= n:
            break
        ref = s.bricks[int(rng.integers(len(s)))]
        cand = [t for t in rows if t.ref_shape == ref.type.shape]
        tau = cand[int(rng.integers(len(cand)))]
        bt = t24 if tau.tgt_shape == "2x4" else t22
        pos, rot = tau.apply(ref)
        tgt = Brick(f"b{len(s) + 1}", bt, pos, rot, _COLORS[len(s) % len(_COLORS)])
        if _next_ok(s, ref, tgt, cfg, skills):
            s = s.with_brick(tgt)
    return s if len(s) == n else None


def structure_key(s: Structure) -> tuple:
    """A structure's bricks up to a shift along x (two cases on the same key share their base structure)."""
    x0 = min(b.pos[0] for b in s.bricks)
    return tuple(sorted((b.type.name, b.pos[0] - x0, b.pos[1], b.pos[2], b.rot) for b in s.bricks))


def make_eval_set(seed: int = 0, per_split: int = 8, config: PlannerConfig | None = None,
                  press_check: PressCheck | None = None) -> list[EvalCase]:
    """Generate the cases: for each skill, ``per_split`` seen and ``per_split`` unseen distinct structures.

    The next step must be valid under all four criteria of ``config`` (default :class:`PlannerConfig`:
    operability includes the default robot's hand) and, with ``press_check``, the structure must take the
    insertion press on the target.
    """
    cfg = config or PlannerConfig()
    skills = get_skill_set("paper")
    rng = np.random.default_rng(seed)
    t22 = get_brick_type("duplo_2x2")
    out: list[EvalCase] = []
    used: set[tuple] = set()
    for skill in SKILLS:
        for split in ("seen", "unseen"):
            k = 0
            while k < per_split:
                n = int(rng.integers(2, 8)) if split == "seen" else int(rng.integers(3, 10))
                s = _random_row(rng, n, cfg, skills)
                if s is None or structure_key(s) in used:
                    continue
                options = []
                for ref in s.bricks:
                    vec = SKILL_TAUS[skill].get(ref.type.shape)
                    if vec is None:
                        continue
                    tau = Tau(*vec, ref.type.shape, "2x2")
                    pos, rot = tau.apply(ref)
                    tgt = Brick(f"b{len(s) + 1}", t22, pos, rot, _COLORS[len(s) % len(_COLORS)])
                    if _next_ok(s, ref, tgt, cfg, skills, press_check):
                        options.append((ref, tgt, tau))
                if not options:
                    continue
                ref, tgt, tau = options[int(rng.integers(len(options)))]
                used.add(structure_key(s))
                name = f"{skill}_{split}_{k:02d}"
                from dataclasses import replace

                out.append(EvalCase(name, skill, split, replace(s, name=name), ref.id, tgt, tau))
                k += 1
    return out


def make_training_set(seeds: list[int], exclude: list[Structure], per_split: int = 8,
                      config: PlannerConfig | None = None, press_check: PressCheck | None = None) -> list[EvalCase]:
    """Extra demonstration structures: :func:`make_eval_set`'s cases for each seed, both of its splits, renamed
    ``<skill>_train_<k>`` with split ``train``, without any whose base structure is one of ``exclude`` (the
    evaluation set's seen and unseen structures) or repeats an earlier one."""
    from dataclasses import replace

    used = {structure_key(s) for s in exclude}
    out: list[EvalCase] = []
    counts = {sk: 0 for sk in SKILLS}
    for seed in seeds:
        for c in make_eval_set(int(seed), per_split, config, press_check):
            k = structure_key(c.structure)
            if k in used:
                continue
            used.add(k)
            name = f"{c.skill}_train_{counts[c.skill]:03d}"
            counts[c.skill] += 1
            out.append(replace(c, name=name, split="train", structure=replace(c.structure, name=name)))
    return out


def write_eval_set(cases: list[EvalCase], out_dir: Path, seed: int, extra: dict | None = None) -> list[Path]:
    """Write one design YAML per case (with a ``meta`` block) and ``index.yaml`` (seed, generator, ``extra``
    settings such as the press check, the cases)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    index = {"seed": seed, "generator": "scripts/make_eval_set.py", **(extra or {}), "cases": []}
    for c in cases:
        text = design_yaml(c.structure) + yaml.safe_dump({"meta": c.meta()}, default_flow_style=None, sort_keys=False)
        p = out_dir / f"{c.name}.yaml"
        atomic_write_text(p, text)
        paths.append(p)
        index["cases"].append({"file": p.name, **c.meta()})
    atomic_write_text(out_dir / "index.yaml", yaml.safe_dump(index, default_flow_style=None, sort_keys=False))
    return paths


def load_eval_case(path: str | Path) -> EvalCase:
    """Read one evaluation file back (structure, reference, target, tau)."""
    from brickcraft.bricks.io import load_design

    p = Path(path)
    s = load_design(p)
    meta = yaml.safe_load(p.read_text())["meta"]
    t = meta["next"]["target"]
    tgt = Brick.make(t["id"], t["type"], t["pos"], t["rot"], t["color"])
    ref = s[meta["next"]["reference"]]
    return EvalCase(p.stem, meta["skill"], meta["split"], s, ref.id, tgt, Tau.between(ref, tgt))
