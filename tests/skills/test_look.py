"""The look approach (skills.look): the close look of the hand camera kept for a learned fine phase."""

from __future__ import annotations

import numpy as np
import pytest

from brickcraft.execution.jobs import SimConfig, skill_trial_specs, trial_world
from brickcraft.reasoning.evalset import load_eval_case
from brickcraft.sim.geometry import brick_pose_m
from brickcraft.sim.interface import Action
from brickcraft.skills.learned import LearnedConfig
from brickcraft.skills.look import LookApproachConfig, LookApproachPolicy, LookFrame, look_window


class _Inner:
    """Notes the look it is given and the pose it is handed over at; lets go at once."""

    views: tuple[str, ...] = ("wrist",)
    perception = None
    privileged = False

    def __init__(self) -> None:
        self.look = None
        self.start_m = None
        self.done = False
        self.phase = ""

    def set_look(self, rgb, xy, top=None, top_xy=None) -> None:
        self.look = (np.asarray(rgb).copy(), np.asarray(xy).copy())
        self.top = (top, top_xy)

    def reset(self, ctx, obs) -> None:
        assert self.look is not None, "the look comes before the reset"
        self.start_m = np.asarray(obs.proprio.ee_pos_m, dtype=float).copy()

    def act(self, obs) -> Action:
        self.done = True
        return Action(np.asarray(obs.proprio.ee_pos_m, dtype=float), 0.0, 0.0)


def test_the_look_frame_moves_x_y_only_and_round_trips():
    f = LookFrame(np.array([0.4, -0.02]))
    p = np.arange(11, dtype=float)
    q = f.proprio_in(p)
    assert np.allclose(q[:2], p[:2] - [0.4, -0.02]) and np.array_equal(q[2:], p[2:])
    a = np.array([[0.45, 0.01, 0.2, 0.3, 1.0]])
    assert np.allclose(f.action_out(f.action_in(a)), a)
    assert np.allclose(f.action_in(a)[0, 2:], a[0, 2:])


def test_the_window_is_taken_around_the_point_below_the_camera():
    img = np.zeros((192, 192, 3), np.uint8)
    img[54, 96] = 255  # (u, v) = (48, 27) base px at 2x
    w = look_window(img)
    assert w.shape == (96, 96, 3)
    ii, jj = np.nonzero(w[..., 0])
    assert abs(ii[0] - 48) <= 1 and abs(jj[0] - 48) <= 1


def test_the_inner_policy_gets_the_look_from_above_the_reference_beside_the_held_brick():
    name = "stack_seen_00"
    (spec,) = skill_trial_specs([load_eval_case(f"designs/eval/{name}.yaml")], SimConfig(), 1, 1, start="staging")
    inner = _Inner()
    pol = LookApproachPolicy(inner)
    assert "wrist_hi" in pol.views and "workspace" in pol.views
    with trial_world(spec) as w:
        step = spec.case.plan_step()
        ref_xy = brick_pose_m(step.ref, w.offset)[0][:2]
        r = spec.run_in(w, pol)
    assert r.privileged == 0 and inner.start_m is not None
    rgb, xy = inner.look
    assert rgb.shape == (96, 96, 3) and rgb.dtype == np.uint8 and rgb.std() > 5  # a real image, not blank
    assert np.allclose(xy, inner.start_m[:2], atol=0.004)  # where the hand-over happened
    # the hand camera, 6 cm along the tool's x, is above the reference within the estimate's error
    assert abs(np.hypot(*(xy - ref_xy)) - 0.06) < 0.03
    # the top view: world-aligned, 1 mm per pixel, centred below the camera; the reference's top-face centre
    # shows its colour where its true x/y says (the view knows nothing of the truth: it is proprioception and
    # calibration only)
    top, top_xy = inner.top
    assert top.shape == (96, 96, 3) and abs(np.hypot(*(top_xy - xy)) - 0.06) < 0.002
    col, row = np.round((ref_xy - top_xy) / 0.001 + 47.5).astype(int)
    assert 0 <= row < 96 and 0 <= col < 96
    from brickcraft.bricks.colors import COLORS, rgb

    px = top[row - 1:row + 2, col - 1:col + 2].reshape(-1, 3).mean(axis=0) / 255.0
    names = list(COLORS)
    shade = px.max() / max(rgb(step.ref.color))
    nearest = names[int(np.argmin([np.linalg.norm(np.asarray(rgb(n)) * shade - px) for n in names]))]
    assert nearest == step.ref.color, (nearest, step.ref.color, px)


def test_look_settings_and_checkpoints_are_checked(tmp_path):
    from brickcraft.skills.diffusion import DiffusionPolicy
    from brickcraft.skills.learned import expected_policy_config, load_learned_policy

    with pytest.raises(ValueError, match="camera_height_m"):
        LookApproachConfig(camera_height_m=0.0)
    assert LearnedConfig(approach="look", look={"camera_height_m": 0.2}).look.camera_height_m == 0.2
    tiny = {"encoder": {"resize": 64, "crop": 64, "shift_px": 2, "feature_dim": 16, "channels": [8, 16],
                        "strides": [2, 2], "keypoints": 8},
            "unet": {"down_dims": [16, 32], "kernel_size": 3, "n_groups": 4, "step_embed_dim": 16}}
    net = DiffusionPolicy(expected_policy_config("small_look", tiny))
    net.fit_normalizers(np.random.default_rng(0).normal(size=(20, 5)), np.random.default_rng(1).normal(size=(20, 11)))
    path = net.save_checkpoint(tmp_path / "p.pt", {"overlay": "dim", "start": "look"})
    pol = load_learned_policy(LearnedConfig(checkpoint=str(path), preset="small_look", approach="look"), tiny)
    assert isinstance(pol, LookApproachPolicy)
    with pytest.raises(ValueError, match="pass policy.approach=look"):
        load_learned_policy(LearnedConfig(checkpoint=str(path), preset="small_look", approach="coarse"), tiny)
    with pytest.raises(RuntimeError, match="behind the look approach"):
        pol.inner.reset(type("C", (), {"step": spec_step()})(), None)


def stub_observation(ee_pos_m: np.ndarray):
    """An observation with black workspace, wrist and manual images and the hand at ``ee_pos_m``, tool down."""
    from types import SimpleNamespace

    ee = np.asarray(ee_pos_m, dtype=float)
    proprio = SimpleNamespace(ee_pos_m=ee, ee_quat=np.array([1.0, 0.0, 0.0, 0.0]),
                              as_array=lambda: np.concatenate([ee, [1.0, 0.0, 0.0, 0.0], [0.03], [0.0, 0.0, 0.0]]))
    frame = SimpleNamespace(rgb=np.zeros((96, 96, 3), np.uint8))
    return SimpleNamespace(proprio=proprio, frames={"workspace": frame, "wrist": frame}, commanded=None,
                           manual=SimpleNamespace(rgb=np.zeros((96, 96, 3), np.uint8)))


def spec_step():
    (spec,) = skill_trial_specs([load_eval_case("designs/eval/stack_seen_00.yaml")], SimConfig(), 1, 1)
    return spec.case.plan_step()


def test_a_look_demonstration_records_the_window_and_trains_in_the_look_frame(tmp_path):
    from brickcraft.data.collect import plan_demo_jobs, record_demo
    from brickcraft.data.recording import DemoSettings
    from brickcraft.data.store import EpisodeStore
    from brickcraft.execution.cases import seen_cases

    with pytest.raises(ValueError, match="start 'look' records the look window"):
        DemoSettings(start="look")
    (case, design), = seen_cases("designs/eval", ["beside"], "seen")[:1]
    s = DemoSettings(start="look", zoom=2, zoom_source="look", max_cycles=120)
    (job,) = plan_demo_jobs([case], 1, 0, tmp_path, s, case_files=[design])
    e = record_demo(job)
    ep = dict(np.load(tmp_path / "episodes" / "000000.npz"))
    assert e["start"] == "look" and e["success"]
    assert len(ep["action"]) < e["cycles"]  # the carry to the look pose is not recorded
    assert ep["zoom_rgb"].shape[1:] == (96, 96, 3) and (ep["zoom_rgb"] == ep["zoom_rgb"][0]).all()  # kept, fixed
    assert np.allclose(ep["look_xy_m"], ep["look_xy_m"][0]) and np.allclose(ep["look_xy_m"][0], ep["ee_pos_m"][0, :2],
                                                                          atol=0.004)
    ds = EpisodeStore(tmp_path).as_training_dataset(workspace="raw", zoom=True, look_frame="window")
    got = ds.episodes[0]
    assert np.allclose(got["proprio"][:, :2], ep["proprio"][:, :2] - ep["look_xy_m"][0], atol=1e-6)
    assert np.allclose(got["action"][:, :2], ep["action"][:, :2] - ep["look_xy_m"][0], atol=1e-6)
    assert np.allclose(got["proprio"][:, 2:], ep["proprio"][:, 2:])
    top = EpisodeStore(tmp_path).as_training_dataset(workspace="raw", zoom=True, look_frame="top").episodes[0]
    # x/y from the point below the camera: the hand starts 6 cm from it (the hand-eye offset), whatever the yaw
    assert abs(np.hypot(*top["proprio"][0, :2]) - 0.06) < 0.002
    assert top["zoom_rgb"].shape == ep["zoom_rgb"].shape and not (top["zoom_rgb"][0] == ep["zoom_rgb"][0]).all()
    with pytest.raises(Exception, match="look_frame must be"):
        EpisodeStore(tmp_path).as_training_dataset(workspace="raw", zoom=True, look_frame="sideways")
    # a look that missed: the same demonstration with the expert's path 10 cm away, its reference outside the view
    store = EpisodeStore(tmp_path)
    missed = {k: v for k, v in ep.items() if k != "ws_rgb_raw"}
    missed["action"] = ep["action"].copy()
    missed["action"][:, 0] += 0.10
    store.write_episode(1, missed, {k: v for k, v in e.items() if k not in ("episode", "file", "steps", "bytes",
                                                                           "sha256")})
    kept = store.as_training_dataset(workspace="raw", zoom=True, look_frame="target_xyz", max_ref_offset_m=0.048)
    assert len(kept) == 1 and [d["episode"] for d in kept.dropped] == [1]
    assert 0.09 < kept.dropped[0]["ref_offset_m"] < 0.15
    everything = store.as_training_dataset(workspace="raw", zoom=True, look_frame="target_xyz")  # 0 keeps all
    assert len(everything) == 2 and not everything.dropped
    assert np.allclose(kept.episodes[0]["action"], everything.episodes[0]["action"])
    with pytest.raises(Exception, match="max_ref_offset_m needs a look frame"):
        store.as_training_dataset(workspace="raw", max_ref_offset_m=0.048)
    with pytest.raises(Exception, match="in all 2 episodes"):
        store.as_training_dataset(workspace="raw", look_frame="window", max_ref_offset_m=1e-6)


class _StayNet:
    """A stand-in network: every chunk is "stay where the proprio it reads says the hand is" (its own frame)."""

    def __init__(self) -> None:
        from brickcraft.skills.diffusion import preset_config

        self.config = preset_config("small_look")
        self.seen_proprio = None

    def predict_action_samples(self, obs, k, seed=None, noise_scale=1.0):
        p = np.asarray(obs["proprio"])[-1]
        self.seen_proprio = p.copy()
        a = np.concatenate([p[:3], [0.0, 1.0]])
        return np.repeat(a[None, None], self.config.action_horizon, axis=1).repeat(k, axis=0)


def test_the_learned_policy_reads_and_acts_in_the_look_frame():
    from brickcraft.skills.learned import LearnedPolicy

    net = _StayNet()
    pol = LearnedPolicy(net, LearnedConfig(rules={"velocity_limit": {"enabled": False}}))
    assert pol.views == ("workspace", "wrist")  # the window comes from the approach, not a view of its own
    look_xy = np.array([0.41, -0.03])
    window = np.full((96, 96, 3), 90, np.uint8)
    pol.set_look(window, look_xy)
    step = spec_step()
    ee = np.array([0.43, -0.01, 0.2])
    obs = stub_observation(ee)
    pol.reset(type("C", (), {"step": step})(), obs)
    a = pol.act(obs)
    assert np.allclose(net.seen_proprio[:2], ee[:2] - look_xy) and net.seen_proprio[2] == pytest.approx(ee[2])
    assert np.allclose(a.pos_m[:2], ee[:2], atol=1e-9)  # back in the world frame: "stay" stays
    assert (pol.history.observation()["zoom_rgb"][-1] == window).all()


def test_a_trial_gets_a_fresh_look_approach_not_a_coarse_one():
    from brickcraft.evaluation.policies import trial_policy
    from brickcraft.skills.null_policy import NullPolicy

    base = LookApproachPolicy(NullPolicy(), LookApproachConfig(camera_height_m=0.2))
    fresh = trial_policy(base, 7)
    assert type(fresh) is LookApproachPolicy and fresh is not base and fresh.cfg.camera_height_m == 0.2
