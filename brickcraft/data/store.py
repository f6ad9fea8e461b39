"""On-disk episode store: one folder per dataset, one compressed ``.npz`` per episode, a JSON-lines index.

Layout::

    <root>/meta.json                 format version, fields (dtype, per-step shape, unit), fps, creator config
    <root>/index.jsonl               one line per finished episode (metadata), written after its npz is in place
    <root>/episodes/000123.npz       per-step arrays of episode 123
    <root>/episodes/000123.<layer>.npz   derived arrays (e.g. ``manual_dim``: the situated-manual frames)
    <root>/layers/<layer>.jsonl      index of a derived layer
    <root>/index.lock                advisory lock serialising index updates across processes

Every file is written through :mod:`brickcraft.atomic` (a hidden ``.<name>.tmp-<pid>-...`` temporary, then
``os.replace``); the index is rewritten whole under ``index.lock``. An episode is *done* only when its npz exists
and its index line names it with the npz's checksum; a writer killed at any point leaves nothing a reader trusts.

``meta.json`` and the index lines are read with :func:`brickcraft.safeload.load_json`: a duplicate key, a line
that is not an entry, or an episode listed twice is a :class:`StoreError` naming the file and line. ``meta.json``
also records the settings the episodes were recorded with (``recording``); reopening the store for recording
with other settings is refused (:func:`recording_diff`), so one store never mixes two kinds of demonstration.
The strict readers and the settings comparison live in :mod:`brickcraft.data.store_meta`.
"""

from __future__ import annotations

import fcntl
import functools
import hashlib
import json
import re
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Iterator

import numpy as np

from brickcraft.atomic import atomic_path, atomic_write_bytes, sweep_stale
from brickcraft.data.recording import stored_recording
from brickcraft.data.store_meta import (  # StoreError, recording_diff: public here too
    StoreError, _json_default, _shown, read_index, read_meta, recording_diff)

FORMAT = "brickcraft-episodes"
FORMAT_VERSION = 1
FPS = 10

#: Per-step fields: name -> (dtype, shape after the T axis with H/W symbolic, unit, meaning).
STEP_FIELDS: dict[str, tuple[str, tuple, str, str]] = {
    "ws_rgb": ("uint8", ("H", "W", 3), "", "workspace camera RGB, observed before the action"),
    "wrist_rgb": ("uint8", ("Hw", "Ww", 3), "", "wrist camera RGB"),
    "zoom_rgb": ("uint8", ("H", "W", 3), "", "optional: the workspace camera at `zoom` x resolution, cropped "
                 "around the reference (skills.zoom; the recording's `zoom` setting)"),
    "look_xy_m": ("float32", (2,), "m", "optional (`zoom_source: look`): the end effector's observed x/y at the "
                  "look pose, where `zoom_rgb` (the hand camera's centre window) was taken; the same every step"),
    "look_pose": ("float32", (7,), "m, quat xyzw", "optional (`zoom_source: look`): the end effector's position and "
                  "quaternion at the look pose (the top view is made from it; a takeover demonstration's first "
                  "cycle is elsewhere); the same every step"),
    "proprio": ("float32", (11,), "m, quat xyzw, m, N",
                "ee_pos_m(3), ee_quat_xyzw(4), gripper_opening_m(1), wrist_force_n(3)"),
    "action": ("float32", (5,), "m, rad, 0..1", "commanded grasp point xyz (world), yaw, gripper (1 = closed)"),
    "ee_pos_m": ("float32", (3,), "m", "end-effector grasp point, world frame"),
    "gripper": ("float32", (), "m", "gripper opening between the pads"),
    "wrist_force_n": ("float32", (3,), "N", "external force on the hand, world axes"),
    "mask_ref": ("bool", ("H", "W"), "", "ground truth: reference brick pixels in ws_rgb"),
    "mask_str": ("bool", ("H", "W"), "", "ground truth: structure bricks (target excluded)"),
    "mask_grip": ("bool", ("H", "W"), "", "ground truth: robot (gripper and arm) pixels"),
    "mask_tgt": ("bool", ("H", "W"), "", "ground truth: target brick pixels"),
}
#: Per-episode arrays stored in the npz beside the per-step ones.
EPISODE_ARRAYS: dict[str, tuple[str, tuple, str, str]] = {
    "tau": ("int64", (6,), "grid", "task encoding [tx, ty, tz, ttheta, ref_is_2x4, tgt_is_2x4]"),
}
#: Fields of a derived layer (``manual_<style>``) written by augmentation.
LAYER_FIELDS: dict[str, tuple[str, tuple, str, str]] = {
    "manual_rgb": ("uint8", ("H", "W", 3), "", "situated manual of ws_rgb (per step)"),
    "mask_ref_est": ("bool", ("H", "W"), "", "estimated reference mask used for the manual (per step)"),
    "grounded": ("bool", (), "", "alignment succeeded on the first frame (per episode, scalar)"),
    "ref_rgb": ("uint8", ("H", "W", 3), "", "rendered expected state before the step (per episode)"),
    "goal_rgb": ("uint8", ("H", "W", 3), "", "rendered expected state after the step (per episode)"),
}
#: Index keys that vary between identical recordings (left out of :meth:`EpisodeStore.digest`).
VOLATILE = frozenset({"wall_s", "resumed"})
REQUIRED_STEP = ("ws_rgb", "wrist_rgb", "proprio", "action")
_LAYER = re.compile(r"^[a-z][a-z0-9_]*$")


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def field_table(image_hw: tuple[int, int], wrist_hw: tuple[int, int]) -> dict[str, dict]:
    """``meta.json`` field descriptions with the symbolic image sizes filled in."""
    subst = {"H": image_hw[0], "W": image_hw[1], "Hw": wrist_hw[0], "Ww": wrist_hw[1]}
    out = {}
    for group, table in (("step", STEP_FIELDS), ("episode", EPISODE_ARRAYS), ("layer", LAYER_FIELDS)):
        for name, (dtype, shape, unit, doc) in table.items():
            out[name] = {"kind": group, "dtype": dtype, "shape": [subst.get(s, s) for s in shape], "unit": unit,
                         "doc": doc}
    return out


@dataclass
class EpisodeRef:
    """One finished episode: its index metadata and lazily loaded arrays."""

    store: "EpisodeStore"
    info: dict[str, Any]

    @property
    def episode(self) -> int:
        return int(self.info["episode"])

    @property
    def steps(self) -> int:
        return int(self.info["steps"])

    @property
    def path(self) -> Path:
        return self.store.episode_path(self.episode)

    def look_pose(self, arrays: dict[str, np.ndarray] | None = None) -> np.ndarray:
        """float[7]: the end effector's position (m) and quaternion (xyzw) at the look pose, where the kept
        window was taken: the recorded ``look_pose`` when the episode has one, else the first recorded proprio
        (a plain look demonstration's first cycle is the look pose).

        Args:
            arrays: this episode's arrays, loaded with ``proprio`` and ``optional=("look_pose",)`` (read here when
                None).

        Raises:
            StoreError: a takeover episode (``takeover_cycles`` > 0, :mod:`brickcraft.data.takeover`) without
                ``look_pose``: its first cycle is where the network left the brick, so the look's geometry is lost.
        """
        a = arrays if arrays is not None else self.load(("proprio",), optional=("look_pose",))
        if "look_pose" in a:
            return np.asarray(a["look_pose"][0], dtype=np.float64)
        if int(self.info.get("takeover_cycles") or 0) > 0:
            raise StoreError(f"episode {self.episode} ({self.info.get('case')}): a takeover demonstration without "
                             "look_pose (recorded before it was kept); its look's top view cannot be made: record it "
                             "again")
        return np.asarray(a["proprio"][0][:7], dtype=np.float64)

    def load(self, keys: Iterable[str] | None = None, layers: Iterable[str] = (),
             optional: Iterable[str] = ()) -> dict[str, np.ndarray]:
        """Arrays of this episode (all, or ``keys`` plus those of ``optional`` it holds), plus every array of the
        named derived ``layers``."""
        want = None if keys is None else set(keys)
        extra = set(optional)
        out: dict[str, np.ndarray] = {}
        with np.load(self.path) as data:
            for k in data.files:
                if want is None or k in want or k in extra:
                    out[k] = data[k]
        if want is not None and want - set(out):
            raise StoreError(f"episode {self.episode}: no field(s) {sorted(want - set(out))} in {self.path.name}")
        for layer in layers:
            lp = self.store.layer_path(self.episode, layer)
            if self.store.layer_entry(self.episode, layer) is None or not lp.exists():
                raise StoreError(f"episode {self.episode}: layer {layer!r} not written "
                                 f"(run recipes/augment.yaml for it)")
            with np.load(lp) as data:
                out.update({k: data[k] for k in data.files})
        return out


class EpisodeStore:
    """A dataset folder of episodes (see the module docstring).

    Args:
        path: the dataset folder; it must hold ``meta.json`` (use :meth:`create` to make one).
    """

    def __init__(self, path: str | Path) -> None:
        self.root = Path(path)
        self._index_cache: dict[str | None, tuple[tuple, dict[int, dict]]] = {}
        meta_path = self.root / "meta.json"
        if not meta_path.exists():
            raise StoreError(f"no episode store at {self.root} (missing meta.json; create one with "
                             f"EpisodeStore.create or recipes/collect_demos.yaml)")
        self.meta = read_meta(meta_path)
        if self.meta.get("format") != FORMAT or self.meta.get("version") != FORMAT_VERSION:
            raise StoreError(f"{meta_path}: format {self.meta.get('format')!r} version {self.meta.get('version')!r}; "
                             f"this code reads {FORMAT!r} version {FORMAT_VERSION}")

    # --- creation ---------------------------------------------------------------------------------------------
    @classmethod
    def create(cls, path: str | Path, image_hw: tuple[int, int] = (96, 96), wrist_hw: tuple[int, int] | None = None,
               creator: dict | None = None, fps: int = FPS, recording: dict | None = None) -> "EpisodeStore":
        """Open the store at ``path``, creating it if needed; an existing one must have the same image sizes/fps.

        Args:
            path: the dataset folder.
            image_hw, wrist_hw: workspace and wrist image sizes (wrist default: the workspace's).
            creator: who made the store (recorded in ``meta.json``, informational).
            fps: recording rate.
            recording: the settings the episodes are recorded with (JSON-able; recorded as ``meta.recording``).
                Reopening an existing store with other settings raises :class:`StoreError` naming every
                differing key with both values; None skips the check (readers, augmentation).
        """
        root = Path(path)
        wrist_hw = tuple(wrist_hw or image_hw)
        image_hw = tuple(image_hw)
        meta_path = root / "meta.json"
        if meta_path.exists():
            store = cls(root)
            if recording is not None:
                store.check_recording(recording)
            m = store.meta
            have = (tuple(m["image_hw"]), tuple(m["wrist_hw"]), m["fps"])
            if have != (image_hw, wrist_hw, fps):
                raise StoreError(f"{root}: existing store has image_hw={have[0]} wrist_hw={have[1]} fps={have[2]}, "
                                 f"asked for {image_hw} {wrist_hw} {fps}; use another out dir")
            return store
        (root / "episodes").mkdir(parents=True, exist_ok=True)
        meta = {"format": FORMAT, "version": FORMAT_VERSION, "fps": fps, "image_hw": list(image_hw),
                "wrist_hw": list(wrist_hw), "fields": field_table(image_hw, wrist_hw), "creator": creator or {}}
        if recording is not None:
            meta["recording"] = recording
        atomic_write_bytes(meta_path, json.dumps(meta, indent=1, sort_keys=True, default=_json_default).encode())
        return cls(root)

    def recorded_settings(self) -> dict[str, Any] | None:
        """The settings this store's episodes were recorded with, or None when unknown.

        ``meta.recording``, or for stores written before that field existed the creator record of their
        collection; settings added since take their defaults (:func:`brickcraft.data.recording.stored_recording`).
        """
        return stored_recording(self.meta)

    def check_recording(self, asked: dict[str, Any]) -> None:
        """Refuse to record into this store with settings other than those its episodes were recorded with.

        An empty store without a record of settings adopts ``asked`` (written to ``meta.json``).

        Raises:
            StoreError: naming every differing key with the stored and the asked value; also when the store
                holds episodes but no record of their settings.
        """
        stored = self.recorded_settings()
        if stored is None:
            with self._lock():
                n = len(self.entries())
                if n:
                    raise StoreError(f"{self.root / 'meta.json'}: no record of the settings its {n} episodes were "
                                     f"recorded with; cannot resume a collection into it safely (use another out "
                                     f"dir)")
                # an empty store made without settings (EpisodeStore.create(path)): the first recording sets them
                self.meta["recording"] = asked
                atomic_write_bytes(self.root / "meta.json",
                                   json.dumps(self.meta, indent=1, sort_keys=True, default=_json_default).encode())
            return
        diff = recording_diff(stored, asked)
        if diff:
            lines = "; ".join(f"{k}: stored {_shown(a)}, asked {_shown(b)}" for k, (a, b) in diff.items())
            raise StoreError(f"{self.root}: the store was recorded with other settings ({lines}); resuming would "
                             f"mix two kinds of demonstration in one dataset. Use the stored settings or another "
                             f"out dir")

    # --- paths --------------------------------------------------------------------------------------------------
    def episode_path(self, episode: int) -> Path:
        return self.root / "episodes" / f"{int(episode):06d}.npz"

    def layer_path(self, episode: int, layer: str) -> Path:
        return self.root / "episodes" / f"{int(episode):06d}.{layer}.npz"

    def _index_path(self, layer: str | None = None) -> Path:
        return self.root / "index.jsonl" if layer is None else self.root / "layers" / f"{layer}.jsonl"

    @contextmanager
    def _lock(self) -> Iterator[None]:
        with open(self.root / "index.lock", "a+") as f:
            fcntl.flock(f.fileno(), fcntl.LOCK_EX)
            try:
                yield
            finally:
                fcntl.flock(f.fileno(), fcntl.LOCK_UN)

    # --- index --------------------------------------------------------------------------------------------------
    def _read_index(self, layer: str | None = None) -> dict[int, dict]:
        """Episode -> entry, one line each (strict; see :func:`brickcraft.data.store_meta.read_index`)."""
        return read_index(self._index_path(layer), self._index_cache, layer)

    def _write_entry(self, entry: dict, layer: str | None = None) -> None:
        p = self._index_path(layer)
        p.parent.mkdir(parents=True, exist_ok=True)
        with self._lock():
            entries = self._read_index(layer)
            entries[int(entry["episode"])] = entry
            text = "".join(json.dumps(entries[k], sort_keys=True, default=_json_default) + "\n"
                           for k in sorted(entries))
            atomic_write_bytes(p, text.encode())

    def _trusted(self, ep: int, e: dict, layer: str | None) -> bool:
        path = self.episode_path(ep) if layer is None else self.layer_path(ep, layer)
        try:
            return path.stat().st_size == int(e.get("bytes", -1))
        except FileNotFoundError:
            return False

    def entries(self, layer: str | None = None) -> dict[int, dict]:
        """Trusted entries: the index line exists and the npz it names is in place (same byte size)."""
        return {ep: e for ep, e in self._read_index(layer).items() if self._trusted(ep, e, layer)}

    def has(self, episode: int) -> bool:
        """Whether ``episode`` is done (npz + index line)."""
        return self.entry(episode) is not None

    def entry(self, episode: int) -> dict | None:
        """The trusted index entry of ``episode`` (None: not done)."""
        return self.layer_entry(episode, None)

    def layer_entry(self, episode: int, layer: str | None) -> dict | None:
        """The trusted entry of ``episode`` in ``layer`` (None: the raw episode index)."""
        e = self._read_index(layer).get(int(episode))
        return e if e is not None and self._trusted(int(episode), e, layer) else None

    # --- writing ------------------------------------------------------------------------------------------------
    def _check_arrays(self, arrays: dict[str, np.ndarray], table: dict, where: str, per_step: Iterable[str]) -> int:
        hw = {"H": self.meta["image_hw"][0], "W": self.meta["image_hw"][1], "Hw": self.meta["wrist_hw"][0],
              "Ww": self.meta["wrist_hw"][1]}
        unknown = sorted(set(arrays) - set(table))
        if unknown:
            raise StoreError(f"{where}: unknown field(s) {unknown}; known: {sorted(table)}")
        t = None
        per_step = set(per_step)
        for name, arr in arrays.items():
            dtype, shape, _, _ = table[name]
            arr = np.asarray(arr)
            want = tuple(hw.get(s, s) for s in shape)
            if name in per_step:
                got = arr.shape[1:]
                if t is None:
                    t = arr.shape[0] if arr.ndim else -1
                if arr.ndim == 0 or arr.shape[0] != t:
                    raise StoreError(f"{where}: {name} has {arr.shape[0] if arr.ndim else 'no'} steps, expected {t}")
            else:
                got = arr.shape
            if got != want or arr.dtype != np.dtype(dtype):
                step = "[T," if name in per_step else "["
                raise StoreError(f"{where}: {name} must be {dtype}{step}{','.join(map(str, want))}], "
                                 f"got {arr.dtype}{list(arr.shape)}")
        if t == 0:
            raise StoreError(f"{where}: empty episode (0 steps)")
        return int(t or 0)

    def _save_npz(self, path: Path, arrays: dict[str, np.ndarray]) -> int:
        with atomic_path(path) as tmp:
            with open(tmp, "wb") as f:
                np.savez_compressed(f, **arrays)
        return path.stat().st_size

    def write_episode(self, episode: int, arrays: dict[str, np.ndarray], info: dict[str, Any]) -> dict:
        """Write one episode (npz first, then its index line); returns the index entry.

        Args:
            episode: episode number (the file name).
            arrays: the per-step fields (``STEP_FIELDS``; the four ``REQUIRED_STEP`` ones at least) and ``tau``.
            info: JSON-able metadata (tau, ref_id, target_id, structure, skill, split, seed, success, ...).
        """
        missing = [k for k in (*REQUIRED_STEP, "tau") if k not in arrays]
        if missing:
            raise StoreError(f"episode {episode}: missing field(s) {missing}")
        table = {**STEP_FIELDS, **EPISODE_ARRAYS}
        t = self._check_arrays(arrays, table, f"episode {episode}", STEP_FIELDS)
        path = self.episode_path(episode)
        size = self._save_npz(path, arrays)
        entry = {**info, "episode": int(episode), "file": f"episodes/{path.name}", "steps": t, "bytes": size,
                 "sha256": _sha256(path), "tau": [int(v) for v in np.asarray(arrays["tau"]).tolist()]}
        self._write_entry(entry)
        return entry

    def write_layer(self, episode: int, layer: str, arrays: dict[str, np.ndarray], info: dict | None = None) -> dict:
        """Write a derived layer of a done episode (e.g. ``manual_dim``) beside its raw arrays."""
        if not _LAYER.match(layer):
            raise StoreError(f"layer name {layer!r}: use lowercase letters, digits and '_'")
        base = self.entry(episode)
        if base is None:
            raise StoreError(f"episode {episode} is not in the store (cannot add layer {layer!r})")
        per_step = {"manual_rgb", "mask_ref_est"}
        t = self._check_arrays(arrays, LAYER_FIELDS, f"episode {episode} layer {layer}", per_step & set(arrays))
        if t and t != base["steps"]:
            raise StoreError(f"episode {episode} layer {layer}: {t} steps, the episode has {base['steps']}")
        path = self.layer_path(episode, layer)
        size = self._save_npz(path, arrays)
        entry = {**(info or {}), "episode": int(episode), "file": f"episodes/{path.name}", "bytes": size,
                 "sha256": _sha256(path), "base_sha256": base["sha256"]}
        self._write_entry(entry, layer)
        return entry

    # --- maintenance ----------------------------------------------------------------------------------------------
    def clean_temp(self) -> list[Path]:
        """Delete temporary files left by writers that are no longer running; returns what was removed."""
        return [p for d in (self.root, self.root / "episodes", self.root / "layers") for p in sweep_stale(d)]

    def verify(self) -> list[int]:
        """Episodes whose npz no longer matches the SHA-256 in its index line (full read of every file)."""
        return [ep for ep, e in sorted(self.entries().items()) if _sha256(self.episode_path(ep)) != e.get("sha256")]

    def orphans(self) -> list[Path]:
        """Episode files without a trusted index line (a writer died between npz and index): redone on resume."""
        done = self.entries()
        out = []
        for p in sorted((self.root / "episodes").glob("[0-9]*.npz")):
            stem = p.name.split(".")[0]
            if p.name == f"{stem}.npz" and int(stem) not in done:
                out.append(p)
        return out

    # --- reading ------------------------------------------------------------------------------------------------
    def episodes(self, skill: str | Iterable[str] | None = None, split: str | Iterable[str] | None = None,
                 success: bool | None = None, layer: str | None = None) -> list[EpisodeRef]:
        """Done episodes in episode order, filtered by skill(s), split(s), success, and having ``layer``."""

        def allowed(value, want) -> bool:
            if want is None:
                return True
            return value == want if isinstance(want, str) else value in set(want)

        have_layer = self.entries(layer) if layer is not None else None
        out = []
        for ep, e in sorted(self.entries().items()):
            if not allowed(e.get("skill"), skill) or not allowed(e.get("split"), split):
                continue
            if success is not None and bool(e.get("success")) != success:
                continue
            if have_layer is not None and ep not in have_layer:
                continue
            out.append(EpisodeRef(self, e))
        return out

    def __len__(self) -> int:
        return len(self.entries())

    def layers(self) -> list[str]:
        """Names of the derived layers with an index."""
        d = self.root / "layers"
        return sorted(p.stem for p in d.glob("*.jsonl")) if d.exists() else []

    def digest(self) -> str:
        """Content hash for the engine cache: meta.json plus every trusted index and layer entry.

        Timing fields (``wall_s``) are left out, so the same data recorded on another executor digests the same.
        """
        h = hashlib.sha256()
        h.update((self.root / "meta.json").read_bytes())
        for layer in (None, *self.layers()):
            h.update(repr(layer).encode())
            for ep, e in sorted(self.entries(layer).items()):
                e = {k: v for k, v in e.items() if k not in VOLATILE}
                h.update(json.dumps(e, sort_keys=True, default=_json_default).encode())
        return h.hexdigest()

    def as_training_dataset(self, skill: str | Iterable[str] | None = None, split: str | Iterable[str] | None = None,
                            workspace: str = "manual_dim", goal: bool | str = False, success_only: bool = True,
                            per_skill: int = 0, zoom: bool = False, look_frame: str = "",
                            max_ref_offset_m: float = 0.0):
        """The episodes as the diffusion trainer's ``EpisodeDataset``.

        Args:
            skill, split: filters (see :meth:`episodes`).
            workspace: ``raw`` (ws_rgb as recorded) or a layer name (``manual_dim``, ``manual_bbox``) whose
                ``manual_rgb`` becomes the trainer's ``ws_rgb``.
            goal: add ``goal_rgb``: ``True`` / ``"rendered"`` the rendered after-state (needs a ``manual_*``
                layer, the first one present when ``workspace`` is raw); ``"real"`` the episode's last workspace
                frame; ``"mix"`` rendered for even, real for odd episode numbers (GI-DP's training mix).
            success_only: drop failed demonstrations.
            per_skill: keep at most this many episodes per skill, evenly spaced over that skill's episodes in
                episode order (so over all its structures; the data-scaling rows); 0 = all.
            zoom: add the recorded ``zoom_rgb`` view (a store recorded with ``zoom`` > 0; StoreError otherwise).
            look_frame: ``window``: proprio and actions in the look frame (x/y minus the recorded ``look_xy_m``;
                :class:`~brickcraft.skills.look.LookFrame`), for a ``zoom_source: look`` policy; ``top``: ``zoom_rgb``
                becomes the window's top view of the reference's designed top plane and x/y are relative to its
                centre (:func:`~brickcraft.skills.look.top_view`; the plane from the episode's design file), for
                ``zoom_source: look_top``; ``target``: that top view, with x/y relative to the demonstration's release
                pose (:func:`release_xy_m`), and the target head's label and condition
                (:func:`episode_reference_label`; :mod:`brickcraft.skills.diffusion.target_head`); ``target_xyz``:
                the same with z relative to the target's designed body top (:func:`episode_target_top_z_m`);
                ``""``: none.
            max_ref_offset_m: with a look frame, leave out demonstrations whose reference is not in the look's view:
                its top-face centre (the release x/y less tau's designed offset, :func:`episode_reference_label`)
                farther than this along x or y from the point straight below the hand camera at the look pose
                (0.048 m: the top view's half width). There the look approach's estimate missed: the window shows
                nothing of where the expert went, and one such outlier stretches the action normalizer's range
                several times over. The dataset's ``dropped`` names each one left out. 0 = keep all.
        """
        from brickcraft.skills.look import LookFrame
        from brickcraft.skills.diffusion.dataset import EpisodeDataset

        layer = None if workspace == "raw" else workspace
        if layer is not None and layer not in self.layers():
            raise StoreError(f"{self.root}: no layer {layer!r} (have {self.layers() or 'none'}); run "
                             f"recipes/augment.yaml or use workspace='raw'")
        mode = {True: "rendered", False: ""}.get(goal, goal) if isinstance(goal, bool) else str(goal)
        if mode not in ("", "rendered", "real", "mix"):
            raise StoreError(f"as_training_dataset: goal={goal!r}; use False, True/'rendered', 'real' or 'mix'")
        goal_layer = layer or next((x for x in self.layers() if x.startswith("manual_")), None)
        if mode in ("rendered", "mix") and goal_layer is None:
            raise StoreError(f"{self.root}: goal images need an augmented layer (run recipes/augment.yaml)")
        refs = self.episodes(skill, split, True if success_only else None, layer=layer)
        if mode in ("rendered", "mix"):
            with_goal = self.entries(goal_layer)
            refs = [r for r in refs if r.episode in with_goal]
        if not refs:
            raise StoreError(f"{self.root}: no episodes match skill={skill!r} split={split!r} "
                             f"success_only={success_only} layer={layer!r}")
        if per_skill < 0:
            raise StoreError(f"as_training_dataset: per_skill must be >= 0, got {per_skill}")
        if per_skill:
            refs = subsample_per_skill(refs, int(per_skill))
        if max_ref_offset_m < 0:
            raise StoreError(f"as_training_dataset: max_ref_offset_m must be >= 0, got {max_ref_offset_m}")
        if max_ref_offset_m and not look_frame:
            raise StoreError("as_training_dataset: max_ref_offset_m needs a look frame (a zoom_source look | "
                             "look_top policy)")
        eps, dropped = [], []
        for r in refs:
            a = r.load(("ws_rgb", "wrist_rgb", "proprio", "action", "tau") + (("zoom_rgb",) if zoom or look_frame
                                                                               else ())
                       + (("look_xy_m",) if look_frame else ()), optional=("look_pose",) if look_frame else ())
            top = None  # the look's top view and its centre, made once for the check and the frame
            if max_ref_offset_m:
                top = episode_top_view(r.info, a["zoom_rgb"][0], r.look_pose(a))
                ref_xy, _ = episode_reference_label(r.info, release_xy_m(a["action"]) - top[1])
                off = float(np.abs(ref_xy).max())
                if off > max_ref_offset_m:
                    dropped.append({"episode": int(r.episode), "case": r.info.get("case"),
                                    "ref_offset_m": round(off, 4)})
                    continue
            if not zoom:
                a.pop("zoom_rgb", None)
            z0 = 0.0
            if look_frame in ("top", "target", "target_xyz"):
                if top is None:
                    top = episode_top_view(r.info, a["zoom_rgb"][0], r.look_pose(a))
                view, centre = top
                a["zoom_rgb"] = np.repeat(view[None], len(a["zoom_rgb"]), axis=0)
                if look_frame.startswith("target"):
                    release = release_xy_m(a["action"])
                    a["ref_xy_m"], a["ref_cond"] = episode_reference_label(r.info, release - centre)
                    centre = release
                if look_frame == "target_xyz":
                    z0 = episode_target_top_z_m(r.info)
                a["look_xy_m"] = np.repeat(centre[None], len(a["zoom_rgb"]), axis=0)
            elif look_frame not in ("", "window"):
                raise StoreError(f"as_training_dataset: look_frame must be '', 'window', 'top', 'target' or "
                                 f"'target_xyz', got {look_frame!r}")
            if look_frame:
                a.pop("look_pose", None)  # read for the top view only
                frame = LookFrame(a.pop("look_xy_m")[0], z0)
                a["proprio"] = frame.proprio_in(a["proprio"]).astype(np.float32)
                a["action"] = frame.action_in(a["action"]).astype(np.float32)
            if layer is not None:
                a["ws_rgb_raw"] = a["ws_rgb"]
                a["ws_rgb"] = r.load((), [layer])["manual_rgb"]
            if mode == "real" or (mode == "mix" and r.episode % 2 == 1):
                a["goal_rgb"] = a["ws_rgb_raw"][-1] if "ws_rgb_raw" in a else a["ws_rgb"][-1]
            elif mode:
                a["goal_rgb"] = r.load((), [goal_layer])["goal_rgb"]
            a.pop("ws_rgb_raw", None)
            eps.append(a)
        if not eps:
            raise StoreError(f"{self.root}: in all {len(refs)} episodes the reference is farther than "
                             f"max_ref_offset_m={max_ref_offset_m} from the look's centre")
        return EpisodeDataset(eps, dropped=dropped)


def release_xy_m(action: np.ndarray) -> np.ndarray:
    """float[2]: the commanded x/y (m) at a demonstration's first opening command (``action: float[T, 5]``, the
    gripper last; its last step when it never opens): where the expert put the brick down."""
    act = np.asarray(action, dtype=np.float64)
    opened = np.nonzero(act[:, 4] < 0.5)[0]
    return act[opened[0] if len(opened) else len(act) - 1, :2].copy()


@functools.lru_cache(maxsize=256)
def _case_step(case_file: str):
    """The plan step of a case's design file, read once per process (a store's episodes share a few dozen)."""
    from brickcraft.execution.cases import as_skill_case
    from brickcraft.reasoning.evalset import load_eval_case

    return as_skill_case(load_eval_case(case_file)).plan_step()


def _episode_step(info: dict):
    """The plan step of a demonstration, from the design file its index entry names (its reference checked)."""
    case_file = info.get("case_file")
    if not case_file:
        raise StoreError(f"episode {info.get('episode')}: no case_file in the index (the top view needs the design)")
    step = _case_step(str(case_file))
    if info.get("ref_id") is not None and step.ref.id != info["ref_id"]:
        raise StoreError(f"episode {info.get('episode')}: {case_file}'s reference is {step.ref.id!r}, the index says "
                         f"{info['ref_id']!r}")
    return step


def episode_reference_label(info: dict, release_from_centre_m: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The target head's label and condition for a look demonstration: ``ref_xy_m`` float32[2], the release pose
    (relative to the top view's centre) less tau's designed offset (where the reference's top-face centre is, up to
    how the brick sits in the hand), and ``ref_cond`` float32[4] (the reference's colour and shape)."""
    from brickcraft.bricks.colors import rgb
    from brickcraft.skills.diffusion.target_head import reference_cond
    from brickcraft.skills.servo import tau_offset_xy_m

    step = _episode_step(info)
    off = tau_offset_xy_m(step.tau, step.ref.type, step.ref.rot, step.tgt.type)
    ref_xy = (np.asarray(release_from_centre_m, dtype=np.float64) - off).astype(np.float32)
    return ref_xy, reference_cond(rgb(step.ref.color), step.tau.ref_shape == "2x4")


def episode_target_top_z_m(info: dict) -> float:
    """The designed body top (m) of a demonstration's target, from its reference and tau (the origin of z in the
    ``target_xyz`` frame; :func:`brickcraft.skills.servo.designed_target_top_z_m`)."""
    from brickcraft.sim.geometry import PLATE_ORIGIN_M
    from brickcraft.skills.servo import designed_target_top_z_m

    step = _episode_step(info)
    return designed_target_top_z_m(step.ref, step.tau.dz, float(PLATE_ORIGIN_M[2]))


def episode_top_view(info: dict, window: np.ndarray, proprio0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The top view of a look demonstration's kept ``window`` (:func:`brickcraft.skills.look.top_view`), from the
    end effector's pose where it was taken (``proprio0``: float[>=7], position and quaternion first;
    :meth:`EpisodeRef.look_pose`) and the reference's designed top in the episode's design file."""
    from brickcraft.sim.geometry import PLATE_ORIGIN_M
    from brickcraft.sim.interface import Calibration
    from brickcraft.skills.look import top_view
    from brickcraft.skills.servo import designed_body_top_z_m

    step = _episode_step(info)
    fields = {f: getattr(Calibration, f) for f in ("wrist_cam_offset_m", "wrist_fov_deg")}
    calib = type("WristCalibration", (), fields)()
    z = designed_body_top_z_m(step.ref, float(PLATE_ORIGIN_M[2]))
    return top_view(window, proprio0[:3], proprio0[3:7], calib, z, base_px=int(window.shape[0]))


def subsample_per_skill(refs: list, n: int) -> list:
    """At most ``n`` of ``refs`` per ``info["skill"]``, evenly spaced in episode order (the order kept)."""
    by: dict[str, list] = {}
    for r in sorted(refs, key=lambda r: r.episode):
        by.setdefault(str(r.info.get("skill", "")), []).append(r)
    keep = set()
    for rs in by.values():
        idx = np.unique(np.linspace(0, len(rs) - 1, min(n, len(rs))).round().astype(int))
        keep.update(rs[i].episode for i in idx)
    return [r for r in refs if r.episode in keep]
