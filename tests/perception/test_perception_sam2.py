"""The optional SAM 2 tracker: refused with one clear message when the package or weights are missing (the
case here: sam2 is not a dependency), listed by ``brickcraft stages``, and its tracking logic on a stand-in
predictor."""

import importlib.machinery
import importlib.util
from pathlib import Path

import numpy as np
import pytest

from brickcraft.perception import tracking
from brickcraft.perception.tracking import Sam2Tracker, TrackConfig, make_tracker, sam2_unavailable
from brickcraft.perception.types import EntityMasks

ROOT = Path(__file__).resolve().parents[2]
HAVE_SAM2 = importlib.util.find_spec("sam2") is not None and tracking.SAM2_DEFAULT_CHECKPOINT.is_file()
needs_missing = pytest.mark.skipif(HAVE_SAM2, reason="sam2 and its weights are installed here")


def _fake_sam2_package(monkeypatch, tmp_path, with_cfg: bool = True):
    """Pretend the sam2 package is installed (find_spec finds a folder with the model config)."""
    pkg = tmp_path / "sam2"
    (pkg / "configs" / "sam2.1").mkdir(parents=True)
    if with_cfg:
        (pkg / "configs" / "sam2.1" / "sam2.1_hiera_t.yaml").write_text("model: {}\n")
    spec = importlib.machinery.ModuleSpec("sam2", None, is_package=True)
    spec.submodule_search_locations = [str(pkg)]
    real = importlib.util.find_spec
    monkeypatch.setattr(tracking.importlib.util, "find_spec", lambda name, *a: spec if name == "sam2" else real(name, *a))


@needs_missing
def test_message_names_the_missing_package_and_weights():
    why = sam2_unavailable()
    assert why is not None and why.startswith("tracking.sam2 cannot run")
    assert "'sam2' is not installed" in why and "pip install" in why
    assert "sam2.1_hiera_tiny.pt" in why and "tracking.checkpoint" in why
    assert "\n" not in why  # one line


def test_message_names_only_the_weights_when_the_package_is_there(monkeypatch, tmp_path):
    _fake_sam2_package(monkeypatch, tmp_path)
    why = sam2_unavailable(str(tmp_path / "nowhere.pt"))
    assert why is not None and "not installed" not in why
    assert "nowhere.pt" in why and "do not exist" in why and "dl.fbaipublicfiles.com" in why
    ckpt = tmp_path / "w.pt"
    ckpt.write_bytes(b"x")
    assert sam2_unavailable(str(ckpt)) is None
    assert "model_cfg 'configs/none.yaml'" in sam2_unavailable(str(ckpt), "configs/none.yaml")


@needs_missing
def test_stage_and_pipeline_configs_refuse_before_the_run():
    from brickcraft.engine import registry
    from brickcraft.perception.stages import perception_config

    with pytest.raises(ValueError, match="tracking.sam2 cannot run.*not installed.*sam2.1_hiera_tiny.pt"):
        registry()["tracking.sam2"].Config()
    with pytest.raises(ValueError, match="tracking.sam2 cannot run"):
        perception_config(tracking={"_stage_": "tracking.sam2"})
    with pytest.raises(RuntimeError, match="tracking.sam2 cannot run"):
        make_tracker("sam2")


@needs_missing
def test_cli_validate_reports_one_line_and_exit_code_2(capsys, monkeypatch):
    from brickcraft.cli import main

    monkeypatch.chdir(ROOT)
    rc = main(["validate", "recipes/castle.yaml", "tracking=sam2"])
    err = capsys.readouterr().err
    assert rc == 2
    assert "Traceback" not in err
    assert "perception" in err and "tracking.sam2 cannot run" in err and "pip install" in err
    assert "sam2.1_hiera_tiny.pt" in err


def test_brickcraft_stages_lists_sam2(capsys, monkeypatch):
    from brickcraft.cli import main

    monkeypatch.chdir(ROOT)
    assert main(["stages"]) == 0
    out = capsys.readouterr().out
    block = out[out.index("tracking.sam2"):]
    assert "checkpoint=''" in block and "model_cfg=" in block and "options: tracking=sam2" in block


class _BoxPredictor:
    """Stand-in for SAM2ImagePredictor: the 'object' is every pixel of the image's red channel > 128 in the box."""

    def __init__(self):
        self.img = None
        self.calls = 0

    def set_image(self, rgb):
        self.img = rgb

    def predict(self, box=None, multimask_output=False):
        self.calls += 1
        x0, y0, x1, y1 = (int(round(v)) for v in box)
        m = np.zeros(self.img.shape[:2], bool)
        m[y0:y1 + 1, x0:x1 + 1] = self.img[y0:y1 + 1, x0:x1 + 1, 0] > 128
        return m[None].astype(np.float32), np.ones(1), None


def _img(cx, cy):
    img = np.zeros((96, 96, 3), np.uint8)
    img[cy - 6:cy + 6, cx - 6:cx + 6, 0] = 255
    m = img[..., 0] > 128
    return img, m


def test_sam2_tracker_follows_the_gripper_with_box_prompts():
    img0, m0 = _img(30, 40)
    ref = np.zeros_like(m0)
    ref[60:70, 20:40] = True
    z = np.zeros_like(m0)
    pred = _BoxPredictor()
    tr = make_tracker("sam2", None, TrackConfig(reseed_every=0), sam2={"predictor": pred})
    assert isinstance(tr, Sam2Tracker)
    tr.reset(img0, ref, EntityMasks(ref, m0, z))
    for k in range(1, 6):
        img, m = _img(30 + 3 * k, 40 + 2 * k)
        out = tr.update(img)
        assert (out.gripper == m).all()
    assert pred.calls == 5  # the held-brick mask is empty: no prompt for it
    assert np.array_equal(out.reference, ref)
