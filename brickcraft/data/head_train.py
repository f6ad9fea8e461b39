"""Retrain only the target head of a checkpoint, from the looks of a demonstration store.

``python -m brickcraft.data.head_train SRC STORE DST [--extra-store DIR ...] [--steps 1500] [--colour 0.5] [--seed 0]``

The target head (:mod:`brickcraft.skills.diffusion.target_head`) and the rest of the policy share nothing: the
diffusion part trains in the target frame made from the *labels*, the head learns to find the reference. So the
head can be trained again alone, with settings of its own, and put back: DST is SRC with new head weights (and
the same in its EMA copy), and ``extra["head_retrain"]`` records the command and settings.

``--colour`` adds a colour augmentation to the head's shift, turn, mirror and channel permutation: each view is
blended towards its grey level by up to that fraction and each channel scaled by a gain within ``1 +- colour``,
the condition's colour by exactly the same map. The demonstrations' references come in seven colours; this lets
the head find a reference whose colour it never saw (``docs/protocol.md``).
"""

from __future__ import annotations

import argparse
import logging
import shlex
import sys
import time
from pathlib import Path

import numpy as np
import torch

from brickcraft.data.store import EpisodeStore, StoreError, episode_reference_label, episode_top_view, release_xy_m

log = logging.getLogger(__name__)

#: Rec. 601 luma weights: the grey level a view is blended towards
_LUMA = np.array([0.299, 0.587, 0.114])


def look_head_samples(store: str | Path) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
    """Every successful look episode of ``store`` once: its top view ``uint8[N,H,W,3]``, the head's label
    ``float32[N,2]`` (m) and condition ``float32[N,4]``, and the episodes' index entries.

    Raises:
        StoreError: no successful look episode in the store.
    """
    st = EpisodeStore(store)
    refs = [r for r in st.episodes(None, None, True) if r.info.get("start") == "look"]
    if not refs:
        raise StoreError(f"{store}: no successful look episodes (record them with collect.start=look)")
    views, labels, conds = [], [], []
    for r in refs:
        a = r.load(("zoom_rgb", "proprio", "action"), optional=("look_pose",))
        view, centre = episode_top_view(r.info, a["zoom_rgb"][0], r.look_pose(a))
        label, cond = episode_reference_label(r.info, release_xy_m(a["action"]) - centre)
        views.append(view)
        labels.append(label)
        conds.append(cond)
    return np.stack(views), np.stack(labels), np.stack(conds), [dict(r.info) for r in refs]


def colour_jitter(views: np.ndarray, cond: np.ndarray, strength: float, rng: np.random.Generator
                  ) -> tuple[np.ndarray, np.ndarray]:
    """The same random colour map on each view ``uint8[B,H,W,3]`` and its condition's colour ``float[B,4]``
    (RGB in [-1, 1] first): blend towards the grey level by ``a ~ U(0, strength)``, then per-channel gains
    ``g ~ U(1 - strength, 1 + strength)``, clipped to the valid range."""
    if strength <= 0:
        return views, cond
    n = len(views)
    a = rng.uniform(0.0, strength, n)[:, None]
    g = rng.uniform(1.0 - strength, 1.0 + strength, (n, 3))
    x = views.astype(np.float32) / 255.0
    grey = (x @ _LUMA.astype(np.float32))[..., None]
    x = ((1.0 - a[:, :, None, None]) * x + a[:, :, None, None] * grey) * g[:, None, None, :]
    out = np.clip(x * 255.0 + 0.5, 0, 255).astype(np.uint8)
    c = np.array(cond, dtype=np.float32, copy=True)
    rgb = (c[:, :3] + 1.0) / 2.0
    rgb = ((1.0 - a) * rgb + a * (rgb @ _LUMA)[:, None]) * g
    c[:, :3] = np.clip(rgb, 0.0, 1.0) * 2.0 - 1.0
    return out, c


def retrain_head(src: str | Path, store: str | Path, dst: str | Path, steps: int = 1500, colour: float = 0.0,
                 seed: int = 0, lr: float = 1e-3, batch: int = 64, command: str = "",
                 extra_stores: tuple[str | Path, ...] = ()) -> dict:
    """Train the head of ``src`` afresh on the looks of ``store`` (and of each of ``extra_stores``) and write
    ``dst``; returns the settings and timing."""
    from brickcraft.skills.diffusion import DiffusionPolicy
    from brickcraft.skills.diffusion.target_head import TargetHead, augment_views

    if steps < 1 or batch < 1 or lr <= 0 or not 0 <= colour < 1:
        raise ValueError(f"head_train: need steps >= 1, batch >= 1, lr > 0 and 0 <= colour < 1 (got steps={steps}, "
                         f"batch={batch}, lr={lr}, colour={colour})")
    policy = DiffusionPolicy.load_checkpoint(src)
    th = policy.config.target_head
    if not th.enabled:
        raise ValueError(f"{src}: this checkpoint has no target head (preset small_look_target has one)")
    parts = [look_head_samples(st) for st in (store, *extra_stores)]
    views, labels, conds = (np.concatenate([p[i] for p in parts]) for i in range(3))
    torch.manual_seed(seed)
    head = TargetHead(th)  # afresh: the same architecture, new weights
    opt = torch.optim.AdamW(head.parameters(), lr=lr, weight_decay=1e-4)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, lr, total_steps=steps, pct_start=0.05)
    rng = np.random.default_rng(seed)
    gen = torch.Generator().manual_seed(seed)
    head.train()
    t0 = time.perf_counter()
    for step in range(steps):
        idx = rng.integers(0, len(views), batch)
        v, lab, c = augment_views(views[idx], labels[idx], conds[idx], th.max_shift_px, th.m_per_px, gen)
        v, c = colour_jitter(v, c, colour, rng)
        loss = head.loss(torch.from_numpy(np.ascontiguousarray(v)), torch.from_numpy(c), torch.from_numpy(lab))
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        sched.step()
        if (step + 1) % 100 == 0 or step + 1 == steps:
            log.info("head %d/%d loss %.3f", step + 1, steps, float(loss.detach()))
    wall = time.perf_counter() - t0
    head.eval()
    policy.nets["target"].load_state_dict(head.state_dict())
    if policy.ema is not None:
        policy.ema.averaged["target"].load_state_dict(head.state_dict())
    info = {"command": command, "src": str(src), "store": str(store),
            "extra_stores": [str(x) for x in extra_stores], "steps": int(steps), "colour": float(colour),
            "seed": int(seed), "lr": float(lr), "batch": int(batch), "looks": int(len(views)), "wall_s": wall}
    policy.save_checkpoint(dst, {**policy.checkpoint_extra, "head_retrain": info})
    return info


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m brickcraft.data.head_train",
                                 description="retrain only the target head of a small_look_target checkpoint")
    ap.add_argument("src", help="a small_look_target policy.pt")
    ap.add_argument("store", help="an episode store recorded with collect.start=look")
    ap.add_argument("dst", help="where to write the checkpoint with the new head")
    ap.add_argument("--extra-store", action="append", default=[], metavar="DIR",
                    help="another look store whose looks join the training set (repeatable)")
    ap.add_argument("--steps", type=int, default=1500)
    ap.add_argument("--colour", type=float, default=0.0, help="colour augmentation strength, 0 (off) to < 1")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--batch", type=int, default=64)
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="[%(name)s] %(message)s")
    args_given = sys.argv[1:] if argv is None else list(argv)
    command = " ".join(["python -m brickcraft.data.head_train", *(shlex.quote(a) for a in args_given)])
    try:
        info = retrain_head(args.src, args.store, args.dst, args.steps, args.colour, args.seed, args.lr, args.batch,
                            command, tuple(args.extra_store))
    except (ValueError, StoreError, FileNotFoundError) as e:
        print(f"head_train: {e}", file=sys.stderr)
        return 2
    print(f"{args.dst}: head retrained on {info['looks']} looks, {info['steps']} steps in {info['wall_s']:.0f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
