"""The target head (skills.diffusion.target_head): the reference found in the look's top view, the target by tau."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from brickcraft.skills.diffusion import DiffusionPolicy, preset_config
from brickcraft.skills.diffusion.config import TargetHeadConfig
from brickcraft.skills.diffusion.target_head import TargetHead, augment_views, reference_cond


def _dot_views(xy_px: np.ndarray, size: int = 32) -> np.ndarray:
    """uint8[B,size,size,3] black views with a 3x3 white square centred at column x, row y."""
    out = np.zeros((len(xy_px), size, size, 3), np.uint8)
    for i, (x, y) in enumerate(np.asarray(xy_px, dtype=int)):
        out[i, y - 1:y + 2, x - 1:x + 2] = 255
    return out


def test_a_moved_view_moves_its_label_and_colour_alike():
    size, m = 32, 0.001
    half = (size - 1) / 2.0
    xy = np.array([[10, 20], [16, 9], [22, 12], [9, 9]])
    views = _dot_views(xy, size)
    views[..., 1] = 0  # the marker is magenta: (255, 0, 255); its condition says so
    labels = (xy - half) * m  # where the square's centre is, from the view's centre
    cond = np.tile(reference_cond((1.0, 0.0, 1.0), False), (len(xy), 1))
    moved, new, new_cond = augment_views(views, labels, cond, 5, m, torch.Generator().manual_seed(3))
    for v, lab, c in zip(moved, new, new_cond):
        lit = v.max(axis=-1) == 255
        rows, cols = np.nonzero(lit)
        found = np.array([cols.mean(), rows.mean()])
        assert np.allclose((found - half) * m, lab, atol=1e-9)
        colour = v[rows[0], cols[0]]
        assert np.array_equal(colour == 255, c[:3] > 0)  # the channels and the condition permuted alike
    assert not np.allclose(new, labels)  # it did move
    with pytest.raises(ValueError, match="square"):
        augment_views(views[:, :, :30], labels, cond, 5, m)


def test_the_head_learns_to_find_the_square_of_the_named_colour():
    torch.manual_seed(0)
    size, m = 32, 0.001
    half = (size - 1) / 2.0
    head = TargetHead(TargetHeadConfig(enabled=True, channels=8, m_per_px=m))
    opt = torch.optim.Adam(head.parameters(), 3e-3)
    rng = np.random.default_rng(0)
    red, blue = reference_cond((1.0, 0.0, 0.0), False), reference_cond((0.0, 0.0, 1.0), False)

    def batch(n):
        """A red and a blue square; the condition names one, the label is where it is."""
        views = np.zeros((n, size, size, 3), np.uint8)
        labels, cond = np.zeros((n, 2)), np.zeros((n, 4), np.float32)
        for i in range(n):
            a, b = rng.integers(5, size - 5, 2), rng.integers(5, size - 5, 2)
            while np.abs(a - b).max() < 5:
                b = rng.integers(5, size - 5, 2)
            views[i, a[1] - 1:a[1] + 2, a[0] - 1:a[0] + 2, 0] = 255
            views[i, b[1] - 1:b[1] + 2, b[0] - 1:b[0] + 2, 2] = 255
            want_red = rng.integers(2) == 1
            labels[i] = ((a if want_red else b) - half) * m
            cond[i] = red if want_red else blue
        return torch.from_numpy(views), torch.from_numpy(cond), torch.from_numpy(labels)

    for _ in range(300):
        v, c, lab = batch(16)
        loss = head.loss(v, c, lab)
        opt.zero_grad()
        loss.backward()
        opt.step()
    head.eval()
    v, c, lab = batch(64)
    with torch.no_grad():
        err_mm = (head(v, c) - lab).norm(dim=1).numpy() * 1000
    assert np.median(err_mm) < 1.5, np.median(err_mm)


def test_the_target_head_is_checked_and_trained_with_its_own_labels():
    with pytest.raises(ValueError, match="target_head.enabled needs"):
        preset_config("small_look", target_head=TargetHeadConfig(enabled=True))
    with pytest.raises(ValueError, match="target_head.channels"):
        preset_config("small_look_target", target_head=TargetHeadConfig(enabled=True, channels=12))
    pol = DiffusionPolicy(preset_config("small_look_target"))
    b, to, tp = 4, pol.config.obs_horizon, pol.config.pred_horizon
    rng = np.random.default_rng(0)
    batch = {"ws_rgb": rng.integers(0, 255, (b, to, 96, 96, 3), dtype=np.uint8),
             "wrist_rgb": rng.integers(0, 255, (b, to, 96, 96, 3), dtype=np.uint8),
             "zoom_rgb": rng.integers(0, 255, (b, to, 96, 96, 3), dtype=np.uint8),
             "proprio": np.tile(np.r_[0.0, 0.0, 0.2, 0, 0, 0, 1, 0.03, 0, 0, 0], (b, to, 1)).astype(np.float32),
             "action": np.tile(np.r_[0.0, 0.0, 0.2, 0, 1], (b, tp, 1)).astype(np.float32),
             "tau": np.tile([1, 0, 1, 0, 0, 0], (b, 1))}
    pol.fit_normalizers(pol.to_policy_frame(batch["action"], batch["proprio"][:, -1]).reshape(-1, 5),
                        batch["proprio"].reshape(-1, 11))
    with pytest.raises(KeyError, match="ref_xy_m"):
        pol.compute_loss(batch)
    batch["ref_xy_m"] = np.full((b, 2), 0.01, np.float32)
    batch["ref_cond"] = np.tile(reference_cond((0.1, 0.2, 0.8), False), (b, 1))
    pol.compute_loss(batch).backward()
    grads = [p.grad for p in pol.nets["target"].parameters()]
    assert all(g is not None for g in grads) and any(float(g.abs().sum()) > 0 for g in grads)
    xy = pol.predict_reference_xy_m(batch["zoom_rgb"][0, -1], batch["ref_cond"][0])
    assert xy.shape == (2,) and np.all(np.abs(xy) <= 0.048)  # inside the 96-px view
    with pytest.raises(ValueError, match="no target head"):
        DiffusionPolicy(preset_config("small_look_top")).predict_reference_xy_m(batch["zoom_rgb"][0, -1],
                                                                              batch["ref_cond"][0])


def test_the_release_pose_is_the_first_opening_command_and_the_label_takes_tau_off():
    from brickcraft.data.store import release_xy_m

    act = np.array([[0.1, 0.2, 0.3, 0, 1], [0.11, 0.21, 0.2, 0, 1], [0.12, 0.22, 0.15, 0, 0], [0.2, 0.3, 0.3, 0, 0]])
    assert np.allclose(release_xy_m(act), [0.12, 0.22])
    act[:, 4] = 1
    assert np.allclose(release_xy_m(act), [0.2, 0.3])  # never opened: its last step


class _TargetNet:
    """A stand-in network with a target head that answers a fixed reference, or another one for a blank view."""

    def __init__(self, preset: str = "small_look_target") -> None:
        self.config = preset_config(preset)
        self.seen_proprio = None
        self.seen_cond = None

    def predict_reference_xy_m(self, top_rgb, cond):
        self.seen_cond = np.asarray(cond).copy()
        return np.array([0.012, -0.004]) if top_rgb.std() > 0 else np.array([0.0, 0.03])

    def predict_action_samples(self, obs, k, seed=None, noise_scale=1.0):
        p = np.asarray(obs["proprio"])[-1]
        self.seen_proprio = p.copy()
        a = np.concatenate([p[:3], [0.0, 1.0]])
        return np.repeat(a[None, None], self.config.action_horizon, axis=1).repeat(k, axis=0)


@pytest.mark.parametrize("ablate", [None, "blank_look", "wrong_tau"])
def test_the_learned_policy_runs_relative_to_the_target_its_head_reads(ablate):
    from brickcraft.skills.learned import LearnedConfig, LearnedPolicy
    from tests.skills.test_look import spec_step, stub_observation

    net = _TargetNet()
    cfg = LearnedConfig(rules={"velocity_limit": {"enabled": False}}, ablations=[ablate] if ablate else [])
    pol = LearnedPolicy(net, cfg)
    top = np.random.default_rng(0).integers(0, 255, (96, 96, 3), dtype=np.uint8)
    centre = np.array([0.41, -0.03])
    pol.set_look(np.zeros((96, 96, 3), np.uint8), np.zeros(2), top, centre)
    step = spec_step()
    ee = np.array([0.43, -0.01, 0.2])
    obs = stub_observation(ee)
    pol.reset(type("C", (), {"step": step})(), obs)
    a = pol.act(obs)
    ref = np.array([0.0, 0.03]) if ablate == "blank_look" else np.array([0.012, -0.004])
    # stack_seen_00 is a stack: its tau's designed offset is zero; the wrong tau (stack_offset) is one stud along x
    offset = np.array([0.016, 0.0]) if ablate == "wrong_tau" else np.zeros(2)
    assert np.allclose(pol.reference_xy_m, ref) and np.allclose(pol.target_xy_m, ref + offset)
    assert np.allclose(net.seen_proprio[:2], ee[:2] - centre - ref - offset)  # the target frame
    assert np.allclose(a.pos_m[:2], ee[:2], atol=1e-9)  # and back: "stay" stays
    assert net.seen_cond.shape == (4,) and net.seen_cond[3] == 0.0  # a 2x2 reference


def test_a_look_demonstration_is_labelled_with_its_reference_less_tau():
    from brickcraft.bricks.colors import rgb
    from brickcraft.data.store import StoreError, episode_reference_label

    info = {"episode": 3, "case_file": "designs/eval/beside_seen_00.yaml", "ref_id": "b1"}
    ref_xy, cond = episode_reference_label(info, np.array([0.035, -0.002]))
    assert np.allclose(ref_xy, [0.003, -0.002], atol=1e-7)  # beside (2, 0, 0): two studs of 16 mm along +x
    assert np.allclose(cond, reference_cond(rgb("red"), False))
    with pytest.raises(StoreError, match="reference is 'b1', the index says 'b9'"):
        episode_reference_label({**info, "ref_id": "b9"}, np.zeros(2))


def test_absolute_positions_stay_as_they_are_and_only_the_yaw_turns_relative():
    pol = DiffusionPolicy(preset_config("small_look_target_abs"))
    assert pol.config.action_frame == "absolute_pos" and pol.config.target_head.frame_z
    proprio = np.zeros((1, 11))
    proprio[0, :3] = [0.05, -0.02, 0.1]
    proprio[0, 3:7] = [0.0, 0.0, np.sin(0.15), np.cos(0.15)]  # yaw 0.3 rad about z
    act = np.array([[[0.01, 0.002, -0.004, 0.25, 1.0]]])
    framed = pol.to_policy_frame(act, proprio)
    assert np.allclose(framed[..., :3], act[..., :3]) and np.allclose(framed[..., 4], 1.0)
    assert framed[0, 0, 3] == pytest.approx(0.25 - 0.3, abs=1e-5)  # the yaw as in the relative frame
    assert np.allclose(pol.from_policy_frame(framed, proprio), act, atol=1e-6)
    with pytest.raises(ValueError, match="action_frame 'absolute_pos' needs action_dim >= 4"):
        preset_config("small_look_target_abs", action_dim=3)


@pytest.mark.parametrize("ablate", [None, "wrong_tau"])
def test_the_target_frame_takes_z_from_the_designed_layers_and_snaps_to_the_studs(ablate):
    from brickcraft.skills.learned import LearnedConfig, LearnedPolicy
    from brickcraft.skills.servo import designed_target_top_z_m
    from tests.execution.test_staging import CALIB as calib
    from tests.skills.test_look import spec_step, stub_observation

    net = _TargetNet("small_look_target_abs")
    cfg = LearnedConfig(rules={"velocity_limit": {"enabled": False}}, snap_target=True,
                        ablations=[ablate] if ablate else [])
    pol = LearnedPolicy(net, cfg)
    top = np.random.default_rng(0).integers(0, 255, (96, 96, 3), dtype=np.uint8)
    plate = np.asarray(calib.plate_origin_m, dtype=float)
    centre = plate[:2] + np.array([0.2, 0.1])
    pol.set_look(np.zeros((96, 96, 3), np.uint8), np.zeros(2), top, centre)
    step = spec_step()  # stack_seen_00: a 2x2 target straight on the reference, one layer up
    ee = np.array([0.43, -0.01, 0.2])
    obs = stub_observation(ee)
    pol.reset(type("C", (), {"step": step, "calibration": calib})(), obs)
    a = pol.act(obs)
    origin = centre + pol.target_xy_m
    # the head's (0.012, -0.004) off a 2x2's centre lattice (stud corners + 16 mm): snapped onto it
    cells = (origin - plate[:2] - 0.016) / 0.016  # a 2x2's centre: a stud corner plus one pitch
    assert np.allclose(cells, np.round(cells), atol=1e-9)
    unsnapped = centre + np.array([0.012, -0.004]) + (np.array([0.016, 0.0]) if ablate else 0.0)
    assert np.all(np.abs(origin - unsnapped) <= 0.008 + 1e-9)
    z0 = designed_target_top_z_m(step.ref, 1, float(plate[2]))  # the wrong tau (stack_offset's) has dz 1 too
    assert z0 == pytest.approx(float(plate[2]) + (step.tgt.pos[2] + 1) * step.tgt.type.height_m)
    assert np.allclose(net.seen_proprio[:3], np.r_[ee[:2] - origin, ee[2] - z0])  # x, y and z in the target frame
    assert np.allclose(a.pos_m, ee, atol=1e-9)  # and back: "stay" stays
