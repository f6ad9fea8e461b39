"""Episode recording hooks: rerun (via brickcraft.viz.recording.Recorder) and an image strip per step (OpenCV)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from brickcraft.atomic import atomic_write_bytes
from brickcraft.bricks.colors import rgb


class EpisodeRecorder:
    """``on_cycle`` / ``on_step`` callbacks for :func:`brickcraft.execution.episode.execute_plan`.

    Args:
        recorder: a ``brickcraft.viz.recording.Recorder`` (or None).
        image_every: render and log both cameras every N control cycles (0: never; rendering costs time).
        steps_dir: folder for one image strip per step (None: none): up to ``strip_len`` workspace frames recorded
            during the step, left to right, ending with the state after it.
        perception: a perception pipeline (``images()`` -> name: picture) whose situated manual and masks are
            logged under ``perception/`` with every recorded frame (None: none).
    """

    def __init__(self, recorder=None, image_every: int = 5, steps_dir: str | Path | None = None,
                 perception=None, strip_len: int = 6) -> None:
        self.rec = recorder
        self.perception = perception
        self.every = image_every
        self.steps_dir = Path(steps_dir) if steps_dir is not None else None
        self.cycle = 0
        self.strip_len = strip_len
        self._strip: list[np.ndarray] = []  # workspace frames of the current step (already rendered for rerun)
        if self.steps_dir is not None:
            self.steps_dir.mkdir(parents=True, exist_ok=True)

    def on_cycle(self, world, step, obs, action) -> None:
        self.cycle += 1
        rec = self.rec
        if rec is None or not rec.enabled:
            return
        rec.set_frame(self.cycle, world.t * world.cfg.time_step_s)
        pr = obs.proprio
        rec.scalars("action", {"x": action.pos_m[0], "y": action.pos_m[1], "z": action.pos_m[2],
                               "yaw": action.yaw_rad, "gripper": action.gripper})
        rec.scalars("wrist_force", {"x": pr.wrist_force_n[0], "y": pr.wrist_force_n[1], "z": pr.wrist_force_n[2]})
        if self.every and self.cycle % self.every == 0:
            pp = self.perception
            for name in ("workspace", "wrist"):
                shared = pp.frame_now(world.t) if pp is not None and name == "workspace" else None
                frame = obs.frames.get(name) or shared or world.render(name)
                rec.image(f"camera/{name}", frame.rgb)
                if name == "workspace" and self.steps_dir is not None:
                    self._strip.append(frame.rgb)
            if pp is not None:
                for name, img in pp.images().items():
                    rec.image(f"perception/{name}", img)
            self._log_bricks(world)

    def _log_bricks(self, world) -> None:
        # the bricks' true poses, for the viewer only (a recording is not something a skill reads)
        centres, halves, quats, labels, colors = [], [], [], [], []
        for bid, body in world.bodies.items():
            pos, q = world.brick_pose(bid)
            bt = world.brick_of[body].type
            centres.append(pos.tolist())
            halves.append([s / 2 for s in bt.size_m])
            quats.append(q.tolist())
            labels.append(bid)
            colors.append([int(255 * c) for c in rgb(world.brick_of[body].color)])
        if centres:
            self.rec.bricks("world/bricks", centres, halves, quats, colors, labels)

    def on_step(self, world, step, result) -> None:
        if self.rec is not None and self.rec.enabled:
            tau = step.tau.paper() if step.tau is not None else None
            self.rec.text("plan/step", f"step {step.step_id}: {step.tgt.id} ref "
                                       f"{step.ref.id if step.ref else None} tau {tau} -> "
                                       f"{'ok' if result.success else result.failure}")
            self._log_bricks(world)
        if self.steps_dir is not None:
            import cv2

            frames = self._strip
            if len(frames) > self.strip_len - 1:  # evenly spaced over the step, the final state appended below
                idx = np.linspace(0, len(frames) - 1, self.strip_len - 1).round().astype(int)
                frames = [frames[i] for i in idx]
            rgb = np.concatenate(frames + [world.render("workspace").rgb], axis=1)
            self._strip = []
            big = cv2.resize(rgb, (rgb.shape[1] * 3, rgb.shape[0] * 3), interpolation=cv2.INTER_NEAREST)
            path = self.steps_dir / f"step_{step.step_id:02d}.png"
            ok, buf = cv2.imencode(".png", np.ascontiguousarray(big[:, :, ::-1]))
            if not ok:
                raise ValueError(f"could not encode the step picture {path}")
            atomic_write_bytes(path, buf.tobytes(), fsync=False)  # hidden temporary, then rename
