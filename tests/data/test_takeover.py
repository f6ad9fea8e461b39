"""DAgger-style takeover demonstrations: the learned part drives first, only the expert's recovery is recorded."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from brickcraft.data.collect import DemoSettings, plan_demo_jobs, record_demo, takeover_cycles
from brickcraft.data.store import EpisodeStore
from brickcraft.data.takeover import TakeoverPolicy
from brickcraft.execution.cases import seen_cases
from brickcraft.sim.interface import Action

from test_data_collect import EVAL

CHECKPOINT = "brickcraft/skills/weights/policy_small_look_abs2.pt"


class _Learned:
    views, phase, done = ("workspace", "wrist"), "approach", False

    def __init__(self):
        self.calls = 0

    def reset(self, ctx, obs):
        self.reset_with = (ctx, obs)

    def act(self, obs):
        self.calls += 1
        return Action(np.array([0.0, 0.0, 0.2]), 0.0, 1.0)


class _Expert:
    views, phase = (), "lift"

    def __init__(self):
        self.done, self.reset_with, self.label = False, None, None

    def reset(self, ctx, obs, priv):
        self.reset_with = (ctx, obs, priv)
        self.recover_offset_mm = 2.5

    def act(self, obs):
        self.label = Action(np.array([0.01, 0.0, 0.2]), 0.0, 1.0)
        return Action(np.array([0.012, 0.0, 0.2]), 0.0, 1.0)


def _obs():
    return SimpleNamespace(proprio=SimpleNamespace(ee_pos_m=np.zeros(3)), commanded=(np.zeros(3), 0.0))


def test_learned_cycles_first_then_the_expert_is_recorded(monkeypatch):
    monkeypatch.setattr(TakeoverPolicy, "_at_studs", lambda self: False)
    learned, expert = _Learned(), _Expert()
    priv = SimpleNamespace(held_brick=lambda: "t")
    pol = TakeoverPolicy(learned, expert, cycles=3)
    pol.reset("ctx", _obs(), priv)
    for _ in range(3):
        pol.act(_obs())
        assert not pol.recording and pol.label is None and expert.reset_with is None
    a = pol.act(_obs())
    assert learned.calls == 3 and pol.learned_cycles == 3 and pol.recording and pol.offset_mm == 2.5
    assert expert.reset_with[2] is priv and np.allclose(a.pos_m, [0.012, 0, 0.2])
    assert np.allclose(pol.label.pos_m, [0.01, 0, 0.2])  # the recorder stores the expert's label


def test_the_press_or_the_studs_end_the_learned_part_early_and_a_lost_brick_records_nothing(monkeypatch):
    monkeypatch.setattr(TakeoverPolicy, "_at_studs", lambda self: False)
    learned, expert = _Learned(), _Expert()
    pol = TakeoverPolicy(learned, expert, cycles=30)
    pol.reset("ctx", _obs(), SimpleNamespace(held_brick=lambda: "t"))
    pol.act(_obs())
    learned.phase = "press"
    pol.act(_obs())
    assert learned.calls == 1 and pol.recording and pol.learned_phase == "press"
    lost = TakeoverPolicy(_Learned(), _Expert(), cycles=0)
    lost.reset("ctx", _obs(), SimpleNamespace(held_brick=lambda: None))
    assert lost.done and not lost.recording and lost.expert.reset_with is None
    with pytest.raises(ValueError, match="cycles"):
        TakeoverPolicy(_Learned(), _Expert(), cycles=-1)


def test_takeover_settings_are_checked_and_the_cycle_count_is_seeded():
    with pytest.raises(ValueError, match="takeover_checkpoint needs start 'look'"):
        DemoSettings(start="staging", takeover_checkpoint=CHECKPOINT)
    with pytest.raises(ValueError, match="recover_clearance_m"):
        DemoSettings(recover_clearance_m=0.0)
    draws = [takeover_cycles(s, 40) for s in range(200)]
    assert draws == [takeover_cycles(s, 40) for s in range(200)] and min(draws) == 0 and max(draws) == 40


def test_a_takeover_demonstration_records_only_the_expert_from_the_network_state(tmp_path):
    (case, design), = seen_cases(EVAL, ["stack_offset"])[:1]
    s = DemoSettings(start="look", zoom=2, zoom_source="look", takeover_checkpoint=CHECKPOINT, takeover_max_cycles=6)
    (job,) = plan_demo_jobs([case], 1, 3, tmp_path / "ds", s, case_files=[design])
    e = record_demo(job)
    assert 0 <= e["takeover_cycles"] <= 6 and e["takeover_offset_mm"] is not None
    assert e["success"] and e["steps"] > 0
    (ref,) = EpisodeStore(tmp_path / "ds").episodes(success=None)
    ep = ref.load()
    # the first recorded cycle is where the network left the brick: not the look pose the window was taken at
    moved = np.linalg.norm(ep["ee_pos_m"][0][:2] - ep["look_xy_m"][0])
    assert (moved > 1e-3) == (e["takeover_cycles"] > 0)
    assert ep["zoom_rgb"].shape[1:] == (96, 96, 3)
    # so the look's pose is recorded, and the top view and the head's label are made from it
    assert np.allclose(ep["look_pose"][0][:2], ep["look_xy_m"][0], atol=1e-6) and ep["look_pose"].shape[1:] == (7,)
    store = EpisodeStore(tmp_path / "ds")
    ds = store.as_training_dataset(workspace="raw", zoom=True, look_frame="target_xyz", max_ref_offset_m=0.048)
    assert len(ds) == 1 and not ds.dropped and np.abs(ds.episodes[0]["ref_xy_m"]).max() < 0.048


def test_a_takeover_episode_without_its_look_pose_is_refused_not_guessed(tmp_path, monkeypatch):
    from brickcraft.data.store import EpisodeRef, StoreError

    ref = EpisodeRef(store=None, info={"episode": 3, "case": "c", "takeover_cycles": 5})
    with pytest.raises(StoreError, match="episode 3 .*takeover demonstration without look_pose"):
        ref.look_pose({"proprio": np.zeros((2, 11))})
    plain = EpisodeRef(store=None, info={"episode": 4, "case": "c"})
    p = np.arange(22, dtype=float).reshape(2, 11)
    assert np.array_equal(plain.look_pose({"proprio": p}), p[0][:7])  # a plain look demo starts at the look
