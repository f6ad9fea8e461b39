"""Periodic small rollouts during training: closed-loop single-step trials of each periodic checkpoint.

:class:`RolloutHook` is the ``on_checkpoint`` callback of :func:`brickcraft.skills.diffusion.train_policy`: it
loads the checkpoint just written (EMA weights, as evaluation does), runs ``trials`` single-step trials
(:func:`brickcraft.execution.learned_trials.run_learned_trials`, cases spread over the skills, fixed trial seeds so
every checkpoint faces the same placements), appends one JSON line per checkpoint to ``rollouts.jsonl`` and
redraws ``rollouts.png`` (success rate against training step). It is a progress signal, not the paper's
protocol: a handful of trials has a standard error of 10-20 points.
"""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path
from typing import Any

log = logging.getLogger("brickcraft.train")


class RolloutHook:
    """Run small rollouts of each periodic checkpoint and record them under ``out_dir``.

    Args:
        out_dir: training folder (gets ``rollouts.jsonl`` and ``rollouts.png``).
        preset: policy preset the checkpoint was trained with.
        overlay: manual overlay (BrickCraft variant).
        trials: trials per checkpoint (one per case, spread over the split's cases).
        split: ``seen`` or ``unseen`` structures of the evaluation set.
        eval_dir: evaluation-set folder.
        seed: trial-seed base (different from the demonstrations' seeds).
        policy_overrides: the preset overrides the policy was trained with.
        max_cycles: cycle limit of one trial.
        start: where the training demonstrations started (``extra["start"]``): the trials run behind the approach
            that start needs (``look`` for look demonstrations, ``staging`` for staging ones).
    """

    def __init__(self, out_dir: str | Path, preset: str, overlay: str, trials: int, split: str = "seen",
                 eval_dir: str = "designs/eval", seed: int = 5000, policy_overrides: dict | None = None,
                 max_cycles: int = 200, start: str = "") -> None:
        if trials <= 0:
            raise ValueError(f"rollouts: trials must be positive, got {trials}")
        if split not in ("seen", "unseen"):
            raise ValueError(f"rollouts: split must be 'seen' or 'unseen', got {split!r}")
        self.out = Path(out_dir)
        self.preset, self.overlay, self.trials = preset, overlay, int(trials)
        self.split, self.eval_dir, self.seed = split, eval_dir, int(seed)
        self.overrides, self.max_cycles = dict(policy_overrides or {}) or None, int(max_cycles)
        from brickcraft.skills.approach import FINE_PHASE_STARTS

        self.approach = FINE_PHASE_STARTS.get(start, "staging")
        self.wall_s = 0.0

    def __call__(self, step: int, policy: Any = None, path: str | Path = "") -> dict[str, Any]:
        from brickcraft.skills.learned import LearnedConfig, load_learned_policy
        from brickcraft.execution.learned_trials import run_learned_trials

        t0 = time.perf_counter()
        cfg = LearnedConfig(checkpoint=str(path), preset=self.preset, overlay=self.overlay, approach=self.approach)
        load_learned_policy(LearnedConfig(**vars(cfg)), self.overrides)  # fail here, not inside a trial
        trials = run_learned_trials(lambda: load_learned_policy(LearnedConfig(**vars(cfg)), self.overrides),
                                    self.eval_dir, self.split, per_case=1, seed=self.seed,
                                    max_cycles=self.max_cycles, spread=self.trials)
        fails: dict[str, int] = {}
        for t in trials:
            if t["failure"]:
                fails[t["failure"]] = fails.get(t["failure"], 0) + 1
        wall = time.perf_counter() - t0
        self.wall_s += wall
        row = {"step": int(step), "trials": len(trials), "success_rate": sum(t["success"] for t in trials) /
               max(len(trials), 1), "failures": fails, "split": self.split, "wall_s": round(wall, 2)}
        self.out.mkdir(parents=True, exist_ok=True)
        with open(self.out / "rollouts.jsonl", "a") as f:
            f.write(json.dumps(row) + "\n")
        self.plot()
        log.info("rollouts at step %d: %d/%d succeeded (%s) in %.0f s", step, sum(t["success"] for t in trials),
                 len(trials), ", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "no failures", wall)
        return row

    def history(self) -> list[dict[str, Any]]:
        """Every recorded row of ``rollouts.jsonl`` (earlier, resumed runs too), the last one per step."""
        path = self.out / "rollouts.jsonl"
        by_step: dict[int, dict] = {}
        if path.is_file():
            for line in path.read_text().splitlines():
                if line.strip():
                    r = json.loads(line)
                    by_step[int(r["step"])] = r
        return [by_step[k] for k in sorted(by_step)]

    def plot(self) -> Path:
        """Redraw ``rollouts.png``: success rate of the small rollouts against the training step."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        from brickcraft.viz.figures import save_figure

        rows = self.history()
        fig, ax = plt.subplots(figsize=(5, 3))
        ax.plot([r["step"] for r in rows], [100 * r["success_rate"] for r in rows], "o-")
        ax.set_xlabel("training step")
        ax.set_ylabel(f"success, % ({self.trials} {self.split} trials)")
        ax.set_ylim(-5, 105)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        return save_figure(fig, self.out / "rollouts.png", dpi=100)
