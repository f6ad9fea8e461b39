"""Episode store: round trip, atomicity, resume after a kill, filters, dataset adapter, digest."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from brickcraft.data.store import EpisodeStore, StoreError

from data_helpers import info, synthetic_episode


def test_round_trip_arrays_and_metadata(store):
    ep = synthetic_episode(7, seed=3)
    entry = store.write_episode(12, ep, info("beside", "seen", True, seed=3))
    assert (store.root / "episodes" / "000012.npz").exists()
    assert entry["steps"] == 7 and entry["tau"] == ep["tau"].tolist()
    again = EpisodeStore(store.root)
    refs = again.episodes()
    assert [r.episode for r in refs] == [12]
    loaded = refs[0].load()
    assert set(loaded) == set(ep)
    for k, v in ep.items():
        assert loaded[k].dtype == v.dtype and np.array_equal(loaded[k], v), k
    assert refs[0].info["skill"] == "beside" and refs[0].info["seed"] == 3
    assert refs[0].load(["action"]).keys() == {"action"}
    meta = json.loads((store.root / "meta.json").read_text())
    assert meta["fps"] == 10 and meta["fields"]["ws_rgb"]["shape"] == [8, 8, 3]
    assert meta["fields"]["wrist_force_n"]["unit"] == "N"


def test_wrong_shapes_and_fields_are_refused(store):
    ep = synthetic_episode(4)
    bad = dict(ep, ws_rgb=ep["ws_rgb"][:, :4])
    with pytest.raises(StoreError, match="ws_rgb must be uint8"):
        store.write_episode(0, bad, info())
    with pytest.raises(StoreError, match="steps"):
        store.write_episode(0, dict(ep, action=ep["action"][:3]), info())
    with pytest.raises(StoreError, match="unknown field"):
        store.write_episode(0, dict(ep, speed=np.zeros(4)), info())
    with pytest.raises(StoreError, match="missing"):
        store.write_episode(0, {k: v for k, v in ep.items() if k != "tau"}, info())
    assert len(store) == 0 and not list((store.root / "episodes").iterdir())


def test_reopen_with_other_image_size_is_refused(store):
    with pytest.raises(StoreError, match="image_hw"):
        EpisodeStore.create(store.root, (16, 16))
    with pytest.raises(StoreError, match="no episode store"):
        EpisodeStore(store.root / "nowhere")


def test_npz_without_index_line_is_not_done_and_is_redone(store):
    """A writer killed between the npz and its index line: the orphan is ignored, then overwritten."""
    ep = synthetic_episode(5, seed=1)
    store.write_episode(0, synthetic_episode(3), info())
    # simulate the kill: the npz of episode 1 is in place, no index line
    np.savez_compressed(store.episode_path(1), **ep)
    # and a temp file of a dead writer, plus a torn index line
    dead = store.root / "episodes" / ".000002.npz.tmp-999999999-abcd1234"
    dead.write_bytes(b"partial")
    with open(store.root / "index.jsonl", "a") as f:
        f.write('{"episode": 2, "fi')
    again = EpisodeStore(store.root)
    assert not again.has(1) and again.has(0) and [r.episode for r in again.episodes()] == [0]
    assert [p.name for p in again.orphans()] == ["000001.npz"]
    assert dead in again.clean_temp() and not dead.exists()
    again.write_episode(1, ep, info(seed=1))
    assert again.has(1) and again.orphans() == []
    assert np.array_equal(again.episodes()[1].load(["action"])["action"], ep["action"])


def test_replaced_npz_is_not_trusted(store):
    """An index line whose npz was replaced by different content (size differs) is not trusted."""
    store.write_episode(0, synthetic_episode(3), info())
    store.write_episode(1, synthetic_episode(3, seed=1), info())
    assert store.verify() == []
    np.savez_compressed(store.episode_path(0), **synthetic_episode(9))
    assert not EpisodeStore(store.root).has(0)
    # same size, other bytes: still listed as done, but verify() finds it
    p = store.episode_path(1)
    raw = bytearray(p.read_bytes())
    raw[-30] ^= 0xFF
    p.write_bytes(bytes(raw))
    assert store.has(1) and store.verify() == [1]


def test_killed_writer_leaves_nothing_trusted(tmp_path):
    """SIGKILL a process in the middle of writing episodes: every trusted episode loads, nothing half-done."""
    root = tmp_path / "ds"
    EpisodeStore.create(root, (32, 32))
    code = (
        "import sys, numpy as np\n"
        "sys.path.insert(0, %r)\n"
        "from data_helpers import synthetic_episode, info\n"
        "from brickcraft.data.store import EpisodeStore\n"
        "s = EpisodeStore(%r)\n"
        "for i in range(1000):\n"
        "    s.write_episode(i, synthetic_episode(20, 32, i), info(seed=i))\n"
        "    print(i, flush=True)\n"
    ) % (os.path.dirname(__file__), str(root))
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    # wait for a few episodes, then kill mid-stream
    for _ in range(3):
        proc.stdout.readline()
    proc.kill()
    proc.wait()
    store = EpisodeStore(root)
    done = store.episodes()
    assert len(done) >= 3
    for r in done:
        a = r.load()
        assert a["action"].shape == (20, 5)
        assert np.array_equal(a["tau"], synthetic_episode(20, 32, r.episode)["tau"])
    store.clean_temp()
    leftovers = [p.name for p in (root / "episodes").iterdir() if ".tmp-" in p.name]
    assert leftovers == []


def test_filters(store):
    rows = [("stack", "seen", True), ("stack", "unseen", True), ("beside", "seen", False), ("beside", "seen", True),
            ("stack_offset", "seen", True)]
    for i, (sk, sp, ok) in enumerate(rows):
        store.write_episode(i, synthetic_episode(2, seed=i), info(sk, sp, ok, i))
    eps = lambda **kw: [r.episode for r in store.episodes(**kw)]  # noqa: E731
    assert eps() == [0, 1, 2, 3, 4]
    assert eps(skill="stack") == [0, 1]
    assert eps(split="seen") == [0, 2, 3, 4]
    assert eps(skill=["beside", "stack_offset"], success=True) == [3, 4]
    assert eps(success=False) == [2]


def test_training_dataset_adapter(store):
    from brickcraft.skills.diffusion.dataset import EpisodeDataset, SequenceSampler

    for i in range(3):
        store.write_episode(i, synthetic_episode(4 + i, seed=i), info(success=i != 1, seed=i))
    with pytest.raises(StoreError, match="no layer"):
        store.as_training_dataset()
    ds = store.as_training_dataset(workspace="raw")
    assert isinstance(ds, EpisodeDataset) and len(ds) == 2 and ds.num_steps == 4 + 6
    ep = ds.episodes[1]
    assert ep["ws_rgb"].shape == (6, 8, 8, 3) and ep["proprio"].shape == (6, 11) and ep["action"].shape == (6, 5)
    assert ep["tau"].shape == (6,)
    # a manual layer replaces the workspace frames; goal images come from it
    for i in (0, 2):
        t = 4 + i
        manual = np.full((t, 8, 8, 3), 7 + i, np.uint8)
        store.write_layer(i, "manual_dim", {"manual_rgb": manual, "goal_rgb": np.full((8, 8, 3), 9, np.uint8),
                                            "grounded": np.array(True)})
    ds2 = store.as_training_dataset(workspace="manual_dim", goal=True)
    assert len(ds2) == 2 and (ds2.episodes[1]["ws_rgb"] == 9).all() and ds2.has_goal
    real = store.as_training_dataset(workspace="manual_dim", goal="real")
    assert np.array_equal(real.episodes[1]["goal_rgb"], store.episodes()[2].load(["ws_rgb"])["ws_rgb"][-1])
    with pytest.raises(StoreError, match="goal"):
        store.as_training_dataset(workspace="raw", goal="painted")
    batch = SequenceSampler(ds2, 2, 16).batch([0, 5])
    assert batch["ws_rgb"].shape == (2, 2, 8, 8, 3) and batch["action"].shape == (2, 16, 5)
    with pytest.raises(StoreError, match="steps"):
        store.write_layer(0, "manual_bbox", {"manual_rgb": np.zeros((3, 8, 8, 3), np.uint8)})


def test_digest_tracks_content(store):
    d0 = store.digest()
    store.write_episode(0, synthetic_episode(3), info())
    d1 = store.digest()
    assert d1 != d0 and EpisodeStore(store.root).digest() == d1
    store.write_episode(0, synthetic_episode(3, seed=5), info(seed=5))
    assert store.digest() not in (d0, d1)
    from brickcraft.engine.digest import digest

    assert digest(store) == digest(EpisodeStore(store.root))



def test_open_store_stage_is_cached_on_content(store):
    from brickcraft.engine import Pipeline

    store.write_episode(0, synthetic_episode(3), info())
    p = Pipeline({"open": {"stage": "data.store", "config": {"path": str(store.root)}}})
    cache = store.root.parent / "cache"
    r1 = p.run(seed=0, run_dir=store.root.parent / "r1", cache_dir=cache)
    r2 = p.run(seed=0, run_dir=store.root.parent / "r2", cache_dir=cache)
    assert r1["open.store"].digest() == r2["open.store"].digest()
    assert r2.metrics["cache/hits"] == 1
    store.write_episode(1, synthetic_episode(3, seed=1), info(seed=1))
    r3 = p.run(seed=0, run_dir=store.root.parent / "r3", cache_dir=cache)
    assert r3.metrics["cache/hits"] == 0 and len(r3["open.store"]) == 2


# --- safe JSON: duplicate keys and bad index lines are errors, never silently resolved -------------------------
def test_meta_json_with_a_duplicate_key_names_the_file_and_key(store):
    meta = store.root / "meta.json"
    text = meta.read_text()
    # a second "fps" after the first: json.loads would silently keep the last one
    meta.write_text(text.replace('"fps": 10', '"fps": 10,\n "fps": 30', 1))
    with pytest.raises(StoreError, match=r"meta\.json: line \d+: duplicate key 'fps'"):
        EpisodeStore(store.root)


def test_index_line_with_a_duplicate_key_names_the_file_line_and_key(store):
    store.write_episode(0, synthetic_episode(3), info())
    store.write_episode(1, synthetic_episode(3, seed=1), info(seed=1))
    index = store.root / "index.jsonl"
    lines = index.read_text().splitlines()
    lines[1] = lines[1].replace('"success": true', '"success": true, "success": false')
    assert lines[1].count('"success"') == 2
    index.write_text("\n".join(lines) + "\n")
    with pytest.raises(StoreError, match=r"index\.jsonl: line 2: duplicate key 'success'"):
        EpisodeStore(store.root).episodes()


@pytest.mark.parametrize("bad, message", [
    ('{"episode": 0, "fi', r"line 1: not valid JSON"),                  # garbage that is not the torn last line
    ('[1, 2, 3]', r"line 1: not an index entry"),
    ('{"episode": "zero"}', r"line 1: not an index entry"),
    (None, r"line 2: episode 0 is listed twice \(first at line 1\)"),
])
def test_bad_index_lines_are_errors_not_skipped(store, bad, message):
    store.write_episode(0, synthetic_episode(3), info())
    index = store.root / "index.jsonl"
    good = index.read_text()
    index.write_text(good + good if bad is None else bad + "\n" + good)
    with pytest.raises(StoreError, match=message):
        EpisodeStore(store.root).entries()


def test_a_torn_last_line_is_left_out_with_a_warning(store, caplog):
    store.write_episode(0, synthetic_episode(3), info())
    with open(store.root / "index.jsonl", "a") as f:
        f.write('{"episode": 1, "fi')
    with caplog.at_level("WARNING", logger="brickcraft.data"):
        assert list(EpisodeStore(store.root).entries()) == [0]
    assert "line 2 is torn" in caplog.text


# --- recording settings: a store never mixes two kinds of demonstration ------------------------------------------
def _rec(**changes) -> dict:
    from brickcraft.data.collect import DemoSettings, recording_settings

    return recording_settings(DemoSettings(**{"image_size": 8, **changes}))


REC = _rec()


def test_reopening_with_other_recording_settings_is_refused_naming_every_key(tmp_path):
    root = tmp_path / "ds"
    EpisodeStore.create(root, (8, 8), recording=REC).write_episode(0, synthetic_episode(3), info())
    assert json.loads((root / "meta.json").read_text())["recording"] == REC
    # the same settings (2 == 2.0 for a float field given as an int) reopen as before
    assert len(EpisodeStore.create(root, (8, 8), recording=dict(REC, noise_xy_mm=2))) == 1
    other = dict(REC, masks=False, noise_xy_mm=3.5, policy="learned")
    with pytest.raises(StoreError) as err:
        EpisodeStore.create(root, (8, 8), recording=other)
    msg = str(err.value)
    assert "masks: stored True, asked False" in msg and "noise_xy_mm: stored 2.0, asked 3.5" in msg
    assert "policy: stored 'scripted_expert', asked 'learned'" in msg and "dart_xy_mm" not in msg
    with pytest.raises(StoreError, match=r"extra: stored \(absent\), asked 1"):
        EpisodeStore.create(root, (8, 8), recording=dict(REC, extra=1))
    # a setting added to DemoSettings after the store was written counts as its default
    meta = json.loads((root / "meta.json").read_text())
    del meta["recording"]["dart_xy_mm"]
    (root / "meta.json").write_text(json.dumps(meta))
    assert len(EpisodeStore.create(root, (8, 8), recording=REC)) == 1
    with pytest.raises(StoreError, match="dart_xy_mm: stored 0.0, asked 2.0"):
        EpisodeStore.create(root, (8, 8), recording=_rec(dart_xy_mm=2.0))
    # readers (recording=None) are not affected
    assert len(EpisodeStore.create(root, (8, 8))) == 1


def test_a_store_with_episodes_and_no_settings_record_is_not_resumed(store):
    store.write_episode(0, synthetic_episode(3), info())  # created with creator={"test": True}
    with pytest.raises(StoreError, match="no record of the settings"):
        EpisodeStore.create(store.root, (8, 8), recording=REC)


def test_an_empty_store_without_settings_adopts_those_of_its_first_recording(store):
    store.check_recording(REC)
    assert EpisodeStore(store.root).meta["recording"] == REC
    with pytest.raises(StoreError, match="masks: stored True, asked False"):
        EpisodeStore(store.root).check_recording(dict(REC, masks=False))


def test_a_store_from_before_the_recording_field_is_checked_against_its_creator_config(tmp_path):
    """Stores written by collect.demos before ``meta.recording`` existed kept the settings in creator.config."""
    from dataclasses import asdict

    from brickcraft.data.collect import DemoSettings, recording_settings
    from brickcraft.data.stages import CollectConfig

    old_config = asdict(CollectConfig(image_size=8))
    del old_config["dart_xy_mm"]  # a field added later: such stores were recorded with its default
    root = tmp_path / "old"
    EpisodeStore.create(root, (8, 8), creator={"stage": "collect.demos", "config": old_config})
    assert "recording" not in json.loads((root / "meta.json").read_text())
    EpisodeStore.create(root, (8, 8), recording=recording_settings(DemoSettings(image_size=8)))
    with pytest.raises(StoreError, match="masks: stored True, asked False"):
        EpisodeStore.create(root, (8, 8), recording=recording_settings(DemoSettings(image_size=8, masks=False)))


def test_per_skill_subsample_is_even_over_each_skill_and_keeps_order():
    from types import SimpleNamespace

    from brickcraft.data.store import subsample_per_skill

    refs = [SimpleNamespace(episode=e, info={"skill": "stack" if e < 1000 else "beside"})
            for e in [*range(10), *range(1000, 1004)]]
    kept = [r.episode for r in subsample_per_skill(refs, 3)]
    assert kept == [0, 4, 9, 1000, 1002, 1003] or kept == [0, 4, 9, 1000, 1001, 1003]
    assert [r.episode for r in subsample_per_skill(refs, 50)] == [r.episode for r in refs]


def test_leaving_out_missed_looks_is_refused_for_a_policy_without_a_look():
    from brickcraft.data.train import TrainSettings, load_dataset

    with pytest.raises(ValueError, match="max_ref_offset_m=0.05 needs a look-frame policy"):
        load_dataset(object(), TrainSettings(preset="small", max_ref_offset_m=0.05), "brickcraft")

    class _Store:
        def as_training_dataset(self, *args, **kwargs):
            return kwargs["max_ref_offset_m"]

    # unset: the look's top-view half width for a look-frame policy, off for any other
    assert load_dataset(_Store(), TrainSettings(preset="small"), "brickcraft") == 0.0
    assert load_dataset(_Store(), TrainSettings(preset="gi_dp_look"), "gi_dp", look_frame="window") == 0.048
    assert load_dataset(_Store(), TrainSettings(preset="gi_dp_look", max_ref_offset_m=0.0), "gi_dp",
                        look_frame="window") == 0.0
