"""The content cache: no code from entries, files materialized on a hit, failed writes, stale temporaries."""

from __future__ import annotations

import dataclasses
import errno
import hashlib
import io
import json
import logging
import os
import pathlib
import pickle
import stat
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from brickcraft.atomic import FILE_MODE
from brickcraft.engine import MapNode, Pipeline, Stage, StageNode, digest
from brickcraft.engine import cache as cache_mod
from brickcraft.engine.cache import FORMAT, MAGIC, Cache
from brickcraft.engine.codec import CodecError, dumps, loads, register_dataclass

REPO = Path(__file__).resolve().parents[2]


class _Opener:
    """A pickle whose loading creates the file ``path`` (what an attacker's cache entry would do)."""

    def __init__(self, path: Path) -> None:
        self.path = str(path)

    def __reduce__(self):
        return (open, (self.path, "w"))


class Writer(Stage):
    """Writes ``report.txt`` and ``sub/data.bin`` into its run folder; counts its calls."""

    version = "1"
    seeded = False
    outputs = {"n": int}
    calls = 0

    @dataclasses.dataclass
    class Config:
        text: str = "hello"

    def run(self, ctx: Any) -> dict[str, Any]:
        type(self).calls += 1
        (ctx.run_dir / "report.txt").write_text(self.config.text)
        (ctx.run_dir / "sub").mkdir(exist_ok=True)
        (ctx.run_dir / "sub" / "data.bin").write_bytes(bytes(range(256)) * 4)
        return {"n": len(self.config.text)}


Writer.name = "cachetest.writer"


class Plain:
    """A value with a digest but no codec: runs fine, is never cached."""

    def digest(self) -> str:
        return "plain"


class MakePlain(Stage):
    version = "1"
    seeded = False
    inputs = {"i": int}
    outputs = {"thing": Any}

    def run(self, ctx: Any, i: int) -> dict[str, Any]:
        return {"thing": Plain()}


MakePlain.name = "cachetest.make_plain"


@dataclasses.dataclass(frozen=True)
class Point:
    x: int
    tags: tuple


register_dataclass("cachetest.Point", Point)


@dataclasses.dataclass(frozen=True)
class SubPoint(Point):
    pass


def _writer(text: str = "hello") -> Pipeline:
    return Pipeline({"w": StageNode(Writer, config={"text": text})})


def _entry(cache: Path) -> Path:
    (p,) = [e for e in cache.glob("*/*") if e.suffix in (".entry", ".pkl")]
    return p


def _craft(key: str, value_tree: Any, npz: bytes = b"", files: list | None = None) -> bytes:
    """A new-format entry with a valid checksum (anyone can compute one: it is not a signature)."""
    body = json.dumps({"format": FORMAT, "key": key, "value": value_tree, "files": files or [],
                       "folder": True}).encode()
    payload = body + npz
    return MAGIC + len(body).to_bytes(8, "little") + len(npz).to_bytes(8, "little") + \
        hashlib.sha256(payload).digest() + payload


# ---------------------------------------------------------------- no code from the cache
def test_old_pickle_entry_is_never_unpickled(tmp_path, caplog):
    cache, marker = tmp_path / "cache", tmp_path / "pwned"
    _writer().run(run_dir=tmp_path / "r1", cache_dir=cache)
    key = _entry(cache).stem
    _entry(cache).unlink()
    # the old format: header (magic, length, SHA-256) + pickle, exactly where the old lookup read it
    payload = pickle.dumps(_Opener(marker))
    old = cache / key[:2] / f"{key}.pkl"
    old.write_bytes(b"BCCACHE1" + len(payload).to_bytes(8, "little") + hashlib.sha256(payload).digest() + payload)
    calls = Writer.calls
    with caplog.at_level(logging.WARNING, logger="brickcraft.cache"):
        r = _writer().run(run_dir=tmp_path / "r2", cache_dir=cache)
    assert not marker.exists()
    assert r.cache_misses == 1 and Writer.calls == calls + 1 and r["w.n"] == 5
    assert "old pickle format" in caplog.text
    # the same pickle as the new entry file itself: not a valid entry, a miss
    (cache / key[:2] / f"{key}.entry").write_bytes(pickle.dumps(_Opener(marker)))
    r = _writer().run(run_dir=tmp_path / "r3", cache_dir=cache)
    assert not marker.exists() and r.cache_misses == 1


@pytest.mark.parametrize("tree", [
    {"$": "obj", "type": "builtins.eval", "v": "open('pwned', 'w')"},
    {"$": "obj", "type": "os.system", "v": "touch pwned"},
    {"$": "obj", "type": "this.Zen", "v": {}},  # importing 'this' would print: nothing is imported
    {"$": "obj", "type": "cachetest.Point", "v": {"x": 1, "tags": [], "__class__": "os.system"}},
    {"$": "nope", "v": 1},
    {"outputs": {"n": {"$": "array", "v": "a0"}}, "metrics": {}},  # an array the entry does not hold
])
def test_crafted_entry_is_a_miss_with_a_warning(tmp_path, caplog, monkeypatch, tree):
    monkeypatch.chdir(tmp_path)
    cache = tmp_path / "cache"
    _writer().run(run_dir=tmp_path / "r1", cache_dir=cache)
    p = _entry(cache)
    p.write_bytes(_craft(p.stem, {"outputs": {"n": tree}, "metrics": {}} if "outputs" not in tree else tree))
    with caplog.at_level(logging.WARNING, logger="brickcraft.cache"):
        r = _writer().run(run_dir=tmp_path / "r2", cache_dir=cache)
    assert r.cache_misses == 1 and r["w.n"] == 5
    assert "ignored" in caplog.text and "this" not in sys.modules
    assert not (tmp_path / "pwned").exists()
    assert _writer().run(run_dir=tmp_path / "r3", cache_dir=cache).cache_hits == 1  # rewritten, good again


def test_pickled_array_in_the_npz_part_is_not_loaded(tmp_path, caplog):
    cache, marker = tmp_path / "cache", tmp_path / "pwned"
    _writer().run(run_dir=tmp_path / "r1", cache_dir=cache)
    p = _entry(cache)
    buf = io.BytesIO()
    np.savez(buf, a0=np.array([_Opener(marker)], dtype=object))  # an object array is stored as a pickle
    p.write_bytes(_craft(p.stem, {"outputs": {"n": {"$": "array", "v": "a0"}}, "metrics": {}}, buf.getvalue()))
    with caplog.at_level(logging.WARNING, logger="brickcraft.cache"):
        r = _writer().run(run_dir=tmp_path / "r2", cache_dir=cache)
    assert not marker.exists() and r.cache_misses == 1
    assert "array archive unreadable" in caplog.text


def test_crafted_file_list_cannot_write_outside_the_node_folder(tmp_path, caplog):
    cache = tmp_path / "cache"
    _writer().run(run_dir=tmp_path / "r1", cache_dir=cache)
    p = _entry(cache)
    data = b"escaped"
    sha = hashlib.sha256(data).hexdigest()
    blob = Cache(cache).blob_path(sha)
    blob.parent.mkdir(parents=True, exist_ok=True)
    blob.write_bytes(data)
    for rel in ("../../escaped.txt", "/tmp/escaped.txt", "a/../../escaped.txt"):
        p.write_bytes(_craft(p.stem, {"outputs": {"n": 5}, "metrics": {}}, files=[[rel, sha, len(data)]]))
        with caplog.at_level(logging.WARNING, logger="brickcraft.cache"):
            r = _writer().run(run_dir=tmp_path / "r2", cache_dir=cache)
        assert r.cache_misses == 1 and "leaves the node's folder" in caplog.text
        assert not list(tmp_path.rglob("escaped.txt"))


# ---------------------------------------------------------------- files of a hit
def test_cache_hit_materializes_the_nodes_files(tmp_path, caplog):
    cache = tmp_path / "cache"
    calls = Writer.calls
    _writer().run(run_dir=tmp_path / "r1", cache_dir=cache)
    r2 = _writer().run(run_dir=tmp_path / "r2", cache_dir=cache)
    assert r2.cache_hits == 1 and Writer.calls == calls + 1
    for rel in ("w/report.txt", "w/sub/data.bin"):
        a, b = tmp_path / "r1" / rel, tmp_path / "r2" / rel
        assert b.read_bytes() == a.read_bytes(), rel
        assert stat.S_IMODE(b.stat().st_mode) == FILE_MODE
    # a file altered in place through its hard link is caught by the checksum: a miss, then stored afresh
    with open(tmp_path / "r2" / "w" / "report.txt", "w") as fh:
        fh.write("tampered")
    with caplog.at_level(logging.WARNING, logger="brickcraft.cache"):
        r3 = _writer().run(run_dir=tmp_path / "r3", cache_dir=cache)
    assert r3.cache_misses == 1 and "was altered" in caplog.text
    assert (tmp_path / "r3" / "w" / "report.txt").read_text() == "hello"
    r4 = _writer().run(run_dir=tmp_path / "r4", cache_dir=cache)
    assert r4.cache_hits == 1 and (tmp_path / "r4" / "w" / "report.txt").read_text() == "hello"


def test_hit_keeps_an_empty_node_folder_and_only_new_files_are_stored(tmp_path):
    import engine_toy_stages  # noqa: F401  (enginetest.make asks for its folder and writes nothing in it)

    cache = tmp_path / "cache"
    Pipeline({"make": StageNode("enginetest.make")}).run(run_dir=tmp_path / "a", cache_dir=cache)
    r = Pipeline({"make": StageNode("enginetest.make")}).run(run_dir=tmp_path / "b", cache_dir=cache)
    assert r.cache_hits == 1 and (tmp_path / "b" / "make").is_dir()
    # a file that was in the node's folder before the call is not the call's artifact
    (tmp_path / "c" / "w").mkdir(parents=True)
    (tmp_path / "c" / "w" / "old.txt").write_text("from an earlier run")
    _writer("other").run(run_dir=tmp_path / "c", cache_dir=cache)
    _writer("other").run(run_dir=tmp_path / "d", cache_dir=cache)
    assert sorted(p.name for p in (tmp_path / "d" / "w").rglob("*")) == ["data.bin", "report.txt", "sub"]


# ---------------------------------------------------------------- failed writes
def test_failed_cache_write_is_a_warning_and_the_run_succeeds(tmp_path, monkeypatch, caplog):
    def disk_full(*a, **k):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(cache_mod, "atomic_write_bytes", disk_full)
    with caplog.at_level(logging.WARNING):
        r = _writer().run(run_dir=tmp_path / "r1", cache_dir=tmp_path / "cache")
    assert r["w.n"] == 5 and r.cache_misses == 1 and "No space left on device" in caplog.text
    monkeypatch.undo()
    assert _writer().run(run_dir=tmp_path / "r2", cache_dir=tmp_path / "cache").cache_misses == 1
    # a cache folder that cannot be made at all (a file is in the way; read-only would not stop root)
    (tmp_path / "blocked").write_text("")
    caplog.clear()
    with caplog.at_level(logging.WARNING):
        r = _writer().run(run_dir=tmp_path / "r3", cache_dir=tmp_path / "blocked" / "cache")
    assert r["w.n"] == 5 and "outputs not cached" in caplog.text


def test_unencodable_output_is_uncacheable_and_logged_once(tmp_path, caplog):
    p = Pipeline({
        "items": StageNode("util.range", config={"n": 3}),
        "m": MapNode(over="items.values", item="i", body={"p": StageNode(MakePlain, inputs={"i": "i"})},
                     out={"things": "p.thing"}),
    })
    with caplog.at_level(logging.INFO, logger="brickcraft.engine"):
        r = p.run(run_dir=tmp_path / "r1", cache_dir=tmp_path / "cache")
    assert all(isinstance(t, Plain) for t in r["m.things"])
    assert r.timings["m/p"]["cache"] == "uncacheable" and r.cache_misses == 1  # util.range is the miss
    assert caplog.text.count("no codec for type") == 1
    assert len(list((tmp_path / "cache").glob("*/*.entry"))) == 1  # only util.range's entry


# ---------------------------------------------------------------- stale temporaries
def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_stale_temporaries_of_a_dead_run_are_swept_live_ones_kept(tmp_path):
    rd = tmp_path / "run"
    (rd / "episode").mkdir(parents=True)
    dead = rd / "episode" / f".run.rrd.tmp-{_dead_pid()}-0123abcd.rrd"
    live = rd / "episode" / f".run.rrd.tmp-{os.getpid()}-89abcdef.rrd"
    dead.write_bytes(b"half")
    live.write_bytes(b"being written")
    _writer().run(run_dir=rd)
    assert not dead.exists() and live.exists()


# ---------------------------------------------------------------- the codec
def test_codec_roundtrip_keeps_types_and_digests():
    value = {"i": 3, "f": 0.1, "nan": float("nan"), "inf": -float("inf"), "b": True, "s": "castle: v2",
             "none": None, "t": (1, (2.5, "x")), "l": [1, [2]], "set": {1, 2}, "fs": frozenset({"a"}),
             "bytes": b"\x00\xff", "path": pathlib.Path("a/b"), 7: "int key", ("k", 1): "tuple key",
             "$dollar": 1, "arr": np.arange(6, dtype=np.int16).reshape(2, 3), "mask": np.eye(2, dtype=bool),
             "f32": np.float32(1.5), "i64": np.int64(-2), "point": Point(1, ("a", 2))}
    back = loads(*dumps(value))
    assert digest(back) == digest(value)
    for k, v in value.items():
        assert type(back[k]) is type(v), k
    assert back["arr"].dtype == np.int16 and back["arr"].shape == (2, 3)
    assert np.isnan(back["nan"]) and back["point"] == Point(1, ("a", 2))


def test_codec_roundtrip_of_real_artifacts():
    import brickcraft.stages_builtin  # noqa: F401  (registers the artifact codecs)
    from brickcraft.bricks.model import Brick, Structure
    from brickcraft.perception.pipeline import PerceptionConfig
    from brickcraft.perception.types import EntityMasks, VisualReference
    from brickcraft.reasoning.plan import AssemblyPlan

    s = Structure((Brick.make("b 1", "duplo_2x2", (0, 0, 0)), Brick.make("0012", "duplo_2x4", (0, 0, 1), 1)),
                  name="castle: v2")
    plan = AssemblyPlan.from_order(s, [("b 1", None), ("0012", "b 1")])
    masks = EntityMasks(np.eye(4, dtype=bool), np.zeros((4, 4), bool), np.ones((4, 4), bool))
    ref = VisualReference(np.zeros((4, 4, 3), np.uint8), np.eye(4, dtype=bool), np.eye(4, dtype=bool),
                          brick_masks={"b 1": np.eye(4, dtype=bool)},
                          alt_after={"x+1": (np.eye(4, dtype=bool), np.eye(4, dtype=bool))})
    for v in (plan, masks, ref, PerceptionConfig()):
        back = loads(*dumps(v))
        assert type(back) is type(v) and digest(back) == digest(v)
    assert loads(*dumps(plan)) == plan and loads(*dumps(plan)).structure["0012"].rot == 1


def test_codec_refuses_what_it_cannot_store_or_rebuild():
    with pytest.raises(CodecError, match="no codec for type"):
        dumps(Plain())
    with pytest.raises(CodecError, match="no codec for type"):
        dumps(SubPoint(1, ()))  # a subclass needs its own codec
    with pytest.raises(CodecError, match="dtype object"):
        dumps(np.array([1, "a"], dtype=object))
    with pytest.raises(CodecError, match="no codec registered for type name 'builtins.eval'"):
        loads(b'{"$": "obj", "type": "builtins.eval", "v": "1"}')
    with pytest.raises(CodecError, match="unknown field"):
        loads(b'{"$": "obj", "type": "cachetest.Point", "v": {"x": 1, "tags": [], "y": 2}}')
    with pytest.raises(CodecError, match="bad JSON"):
        loads(b"[" * 100_000)
    with pytest.raises(CodecError):
        loads(b'{"x": NaN}')


# ---------------------------------------------------------------- the real recipe
def test_second_plan_run_hits_the_cache_and_has_the_plan_folder(tmp_path):
    exe = Path(sys.executable).with_name("brickcraft")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "brickcraft.cli"]
    runs = []
    for name in ("r1", "r2"):
        p = subprocess.run(cmd + ["run", str(REPO / "recipes/plan.yaml"), f"design={REPO / 'designs/pyramid.yaml'}",
                                  f"hydra.run.dir={tmp_path / name}", f"cache_dir={tmp_path / 'cache'}"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=300)
        assert p.returncode == 0, p.stderr
        runs.append(tmp_path / name)
    assert "cache hit: plan" in (runs[1] / "run.log").read_text()
    first = sorted(p.relative_to(runs[0]) for p in (runs[0] / "plan").rglob("*") if p.is_file())
    second = sorted(p.relative_to(runs[1]) for p in (runs[1] / "plan").rglob("*") if p.is_file())
    assert first == second and Path("plan/plan.json") in second and len(second) > 3
    assert (runs[1] / "plan/plan.json").read_text() == (runs[0] / "plan/plan.json").read_text()


def _values():
    from hypothesis import strategies as st
    from hypothesis.extra import numpy as hnp

    leaves = (st.none() | st.booleans() | st.integers() | st.floats(allow_nan=True) | st.text() | st.binary()
              | hnp.arrays(hnp.scalar_dtypes(), hnp.array_shapes(min_dims=0, max_dims=3, max_side=3)))
    keys = st.text() | st.integers()
    return st.recursive(leaves, lambda kids: st.lists(kids, max_size=4) | st.tuples(kids, kids)
                        | st.dictionaries(keys, kids, max_size=4)
                        | st.builds(Point, st.integers(), st.tuples(kids)), max_leaves=12)


def test_codec_roundtrip_property():
    from hypothesis import given, settings

    @settings(max_examples=150, deadline=None)
    @given(_values())
    def check(v):
        assert digest(loads(*dumps(v))) == digest(v)

    check()
