"""What a demonstration store records about how it was recorded: :class:`DemoSettings` and its ``meta.json`` form.

Plain data (no simulator, no closed loop), so the store can check a resumed collection's settings without
importing collection itself.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any


#: where a demonstration's held brick starts (``coarse``: staging + the coarse approach, see DemoSettings.start)
DEMO_STARTS = ("held", "staging", "hover", "coarse", "look")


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
        zoom: also record ``zoom_rgb``, the reference-centred crop of the workspace camera rendered at ``zoom`` x
            its resolution (:mod:`brickcraft.skills.zoom`); 0 = none (stores recorded before this field).
        zoom_source: ``workspace``: ``zoom_rgb`` is the reference-centred crop of the workspace camera; ``wrist``:
            the fixed window of the 2x hand camera (:func:`brickcraft.skills.zoom.wrist_zoom`), recorded when
            ``zoom`` > 0; ``look``: the hand camera's centre window kept from the look pose (``start: look``), with
            ``look_xy_m``.
        start: where the held brick starts (``brickcraft.execution.trial.STARTS``): ``held`` above the target
            (the old protocol; the default of stores recorded before this field) or ``staging``, a staging pose
            drawn from the trial seed independently of the target (issue #15), or ``hover``: above the target
            within the coarse estimate's error (demonstrations of the fine phase behind the coarse approach,
            :mod:`brickcraft.skills.approach`; a privileged demonstrator setup), or ``coarse``: the staging start,
            then the non-learned coarse approach from pixels, then the expert; only the expert's fine phase from
            that hover is recorded (the hover's error is the one the camera jitter causes in trials), or ``look``: the
            staging start, then the non-learned look approach (:mod:`brickcraft.skills.look`), then the expert;
            only the expert's cycles from the look pose are recorded.
        takeover_checkpoint: DAgger-style takeover demonstrations (``start: look`` only;
            :mod:`brickcraft.data.takeover`): this learned checkpoint drives the fine phase first, for a number of
            cycles drawn uniformly from ``[0, takeover_max_cycles]`` by the demonstration's seed (fewer when its
            press begins), then the expert takes over from that state; only the expert's cycles are recorded.
            ``""``: none (the expert from the look pose).
        takeover_preset: that checkpoint's policy preset.
        takeover_max_cycles: the most cycles the learned policy drives.
        recover_clearance_m: the expert's recovery lift after a takeover: the held brick's bottom this far above
            the structure's top (``ScriptedConfig.recover_clearance_m``).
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
    start: str = "held"
    zoom: int = 0
    zoom_source: str = "workspace"
    takeover_checkpoint: str = ""
    takeover_preset: str = "small_look_target_abs"
    takeover_max_cycles: int = 40
    recover_clearance_m: float = 0.015

    def __post_init__(self) -> None:
        if self.takeover_checkpoint and self.start != "look":
            raise ValueError(f"demonstrations: takeover_checkpoint needs start 'look' (the learned fine phase "
                             f"behind the look approach), got start={self.start!r}")
        if self.takeover_max_cycles < 0 or self.recover_clearance_m <= 0:
            raise ValueError(f"demonstrations: takeover_max_cycles must be >= 0 and recover_clearance_m > 0, got "
                             f"{self.takeover_max_cycles} / {self.recover_clearance_m}")
        if self.zoom_source not in ("workspace", "wrist", "look"):
            raise ValueError(f"demonstrations: zoom_source must be 'workspace', 'wrist' or 'look', got "
                             f"{self.zoom_source!r}")
        if (self.start == "look") != (self.zoom_source == "look" and self.zoom > 0):
            raise ValueError("demonstrations: start 'look' records the look window: it needs zoom_source 'look' "
                             f"and zoom > 0, and the look window needs start 'look' (got start={self.start!r}, "
                             f"zoom_source={self.zoom_source!r}, zoom={self.zoom})")
        if self.start not in DEMO_STARTS:
            raise ValueError(f"demonstrations: start must be one of {DEMO_STARTS}, got {self.start!r}")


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
