"""EigenCAM figures: where the workspace encoders of two (or more) policies look, on the same frames.

Frames come either from a recorded episode store (``ws_rgb`` and, when the layer exists, the situated manual
``manual_<overlay>`` of the same steps) or from a freshly run scripted single-step trial (workspace renders plus a
situated manual made from the simulator's ground-truth masks of the reference, gripper and held target, as the
store's ground-truth masks would give). Each policy's workspace encoder sees what it sees when it acts: the
situated manual for BrickCraft (``variant == "brickcraft"``), the raw frame for GI-DP. The heatmap is
:func:`brickcraft.skills.diffusion.policy_eigencam` (first principal component of the encoder's last feature map).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np


@dataclass
class CamFrames:
    """Frames shared by every policy of a figure.

    Attributes:
        raw: uint8[N, H, W, 3] workspace camera frames.
        manual: uint8[N, H, W, 3] situated manuals of the same frames, or None (then BrickCraft sees ``raw``).
        source: where they came from (for the figure caption), e.g. ``store outputs/demos ep 3`` / ``scripted ...``.
    """

    raw: np.ndarray
    manual: np.ndarray | None
    source: str


def _pick(n_total: int, n: int) -> np.ndarray:
    """``n`` indices spread evenly over ``range(n_total)`` (all when fewer)."""
    if n_total <= 0:
        raise ValueError("eigencam: no frames to pick from")
    return np.unique(np.linspace(0, n_total - 1, min(n, n_total)).round().astype(int))


def store_frames(path: str | Path, n: int = 4, episode: int = -1, overlay: str = "dim") -> CamFrames:
    """``n`` evenly spaced steps of one stored episode (``episode`` index; -1 = the first done one).

    The ``manual_<overlay>`` layer is used for BrickCraft when the store has it for that episode.
    """
    from brickcraft.data.store import EpisodeStore

    store = EpisodeStore(path)
    refs = store.episodes()
    if not refs:
        raise ValueError(f"eigencam: episode store {path} has no finished episodes")
    ref = refs[0] if episode < 0 else next((r for r in refs if r.episode == episode), None)
    if ref is None:
        raise ValueError(f"eigencam: episode {episode} is not in {path} (have {[r.episode for r in refs][:10]} ...)")
    layer = f"manual_{overlay}"
    has_layer = store.layer_entry(ref.episode, layer) is not None
    arrays = ref.load(["ws_rgb"], [layer] if has_layer else [])
    idx = _pick(len(arrays["ws_rgb"]), n)
    manual = arrays["manual_rgb"][idx] if has_layer else None
    return CamFrames(arrays["ws_rgb"][idx], manual, f"store {Path(path).name} episode {ref.episode}"
                     + (f" ({layer})" if has_layer else " (no manual layer: raw frames)"))


def scripted_frames(job: Any, n: int = 4, overlay: str = "dim", every: int = 4) -> CamFrames:
    """Run ``job`` (a :class:`~brickcraft.execution.jobs.SkillTrialJob`) with the scripted expert, render the
    workspace every ``every`` control cycles, keep ``n`` evenly spaced frames and their situated manuals from
    ground-truth masks (privileged: the simulator's segmentation buffer)."""
    from brickcraft.perception.overlay import overlay_bbox, overlay_dim
    from brickcraft.perception.segmentation import segment_oracle
    from brickcraft.execution.jobs import run_job

    raw: list[np.ndarray] = []
    manual: list[np.ndarray] = []
    cycle = [0]

    def grab(w, st, obs, action) -> None:
        cycle[0] += 1
        if (cycle[0] - 1) % max(1, every):
            return
        f = w.render("workspace")
        ref_ids = [w.bodies[st.ref.id]] if st.ref is not None and st.ref.id in w.bodies else []
        tgt_ids = [w.bodies[st.tgt.id]] if st.tgt.id in w.bodies else []
        m = segment_oracle(f.seg, ref_ids, [w.robot.body], tgt_ids)
        m.reference = m.structure
        rgb = np.asarray(f.rgb, dtype=np.uint8)
        raw.append(rgb)
        manual.append(overlay_dim(rgb, m).rgb if overlay == "dim" else overlay_bbox(rgb, m).rgb)

    run_job(job, on_cycle=grab)
    idx = _pick(len(raw), n)
    return CamFrames(np.stack(raw)[idx], np.stack(manual)[idx],
                     f"scripted trial {job.case.name} seed {job.seed} (manual_{overlay} from ground-truth masks)")


def policy_inputs(policy: Any, frames: CamFrames) -> np.ndarray:
    """What ``policy``'s workspace encoder sees: the manuals for BrickCraft (when present), else raw frames."""
    if policy.config.variant == "brickcraft" and frames.manual is not None:
        return frames.manual
    return frames.raw


def eigencam_maps(policy: Any, images: np.ndarray) -> np.ndarray:
    """float32[N, H, W] EigenCAM heatmaps in [0, 1] of the policy's workspace encoder for ``images``."""
    from brickcraft.skills.diffusion import policy_eigencam

    return np.stack([policy_eigencam(policy, np.ascontiguousarray(im), "ws") for im in images]).astype(np.float32)


def plot_eigencam_grid(frames: CamFrames, rows: Sequence[tuple[str, np.ndarray, np.ndarray]], path: str | Path,
                       alpha: float = 0.5) -> Path:
    """PNG grid: first row the raw frames, then one row per policy (label, inputs uint8[N,H,W,3], heat
    float32[N,H,W]) with the heatmap over that policy's input. Written atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brickcraft.skills.diffusion import overlay_heatmap
    from brickcraft.viz.figures import save_figure

    n = len(frames.raw)
    fig, axes = plt.subplots(1 + len(rows), n, figsize=(2.0 * n, 2.1 * (1 + len(rows))), squeeze=False)
    for j in range(n):
        axes[0, j].imshow(frames.raw[j])
        axes[0, j].set_title(f"frame {j}", fontsize=8)
        for i, (label, inputs, heat) in enumerate(rows, start=1):
            axes[i, j].imshow(overlay_heatmap(inputs[j], heat[j], alpha))
    axes[0, 0].set_ylabel("workspace", fontsize=8)
    for i, (label, _, _) in enumerate(rows, start=1):
        axes[i, 0].set_ylabel(label, fontsize=8)
    for ax in axes.ravel():
        ax.set_xticks([])
        ax.set_yticks([])
    fig.suptitle(f"EigenCAM of the workspace encoder — {frames.source}", fontsize=9)
    return save_figure(fig, path, dpi=110, bbox_inches="tight")
