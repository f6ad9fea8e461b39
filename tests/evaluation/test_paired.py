"""Two runs' trials.jsonl compared trial by trial: pairing by (name, seed), per-group rows, refusals."""

from __future__ import annotations

import json

import pytest

from brickcraft.evaluation.paired import compare_runs, load_trials, main, paired_markdown, parse_spec


def _write(path, policies):
    rows = []
    for policy, succ in policies.items():
        for i, s in enumerate(succ):
            rows.append({"policy": policy, "name": f"{'stack' if i % 2 else 'beside'}_seen_0{i // 2}",
                         "seed": 1000 + i, "skill": "stack" if i % 2 else "beside",
                         "split": "seen" if i < 4 else "unseen", "success": bool(s)})
    path.write_text("\n".join(json.dumps(r) for r in rows) + "\n")
    return path


def test_paired_rates_differences_and_discordant_counts(tmp_path):
    a = _write(tmp_path / "a.jsonl", {"brickcraft": [1, 1, 1, 0, 1, 0], "null": [0] * 6})
    b = _write(tmp_path / "b.jsonl", {"brickcraft": [1, 0, 1, 1, 0, 0]})
    ra, rb = load_trials(a, "brickcraft"), load_trials(b)
    res = compare_runs(ra, rb)
    assert res["a"].p == pytest.approx(4 / 6) and res["b"].p == pytest.approx(3 / 6)
    assert res["diff"].p == pytest.approx(1 / 6) and res["diff"].n == 6
    assert res["a_only"] == 2 and res["b_only"] == 1
    assert res["diff/stack"].n == 3 and res["a/unseen"].p == pytest.approx(0.5)
    md = paired_markdown(res, "A", "B")
    assert "| all | 6 | 66.7" in md and "| unseen | 2 |" in md and "Won by A only: 2" in md


def test_paired_refuses_ambiguous_unknown_and_unpaired_input(tmp_path):
    a = _write(tmp_path / "a.jsonl", {"brickcraft": [1, 0, 1], "null": [0, 0, 0]})
    with pytest.raises(ValueError, match=r"holds policies \['brickcraft', 'null'\]"):
        load_trials(a)
    with pytest.raises(ValueError, match="no policy 'servo'"):
        load_trials(a, "servo")
    b = _write(tmp_path / "b.jsonl", {"x": [1, 0]})
    with pytest.raises(ValueError, match="1 only in the first"):
        compare_runs(load_trials(a, "null"), load_trials(b))
    res = compare_runs(load_trials(a, "null"), load_trials(b), common=True)
    assert res["diff"].n == 2 and res["left_out_a"] == 1 and res["left_out_b"] == 0
    assert "Not compared (in one run only): 1 trials of A" in paired_markdown(res, "A", "B")
    bad = tmp_path / "bad.jsonl"
    bad.write_text('{"name": "c", "seed": 1, "success": true}\n{"name": "c", "seed": 2}\n')
    with pytest.raises(ValueError, match=r"bad.jsonl:2 lacks success"):
        load_trials(bad)
    bad.write_text('{"name": "c", "seed": 1, "success": "yes"}\n')
    with pytest.raises(ValueError, match="true or false"):
        load_trials(bad)
    bad.write_text("not json\n")
    with pytest.raises(ValueError, match="bad.jsonl:1 is not JSON"):
        load_trials(bad)
    bad.write_text('{"name": "c", "seed": 1, "success": true}\n{"name": "c", "seed": 1, "success": false}\n')
    with pytest.raises(ValueError, match="repeats trial c seed 1"):
        load_trials(bad)


def test_spec_parsing_and_command_line(tmp_path, capsys):
    assert parse_spec("x/trials.jsonl@null") == (tmp_path.__class__("x/trials.jsonl"), "null")
    assert parse_spec("out@2/trials.jsonl")[1] is None
    a = _write(tmp_path / "a.jsonl", {"brickcraft": [1, 1, 0, 0]})
    b = _write(tmp_path / "b.jsonl", {"brickcraft": [0, 1, 0, 0]})
    assert main([str(a), f"{b}@brickcraft"]) == 0
    assert "| all | 4 | 50.0 ± 25.0 | 25.0 ± 21.7 | 25.0 ± 25.0 |" in capsys.readouterr().out
    assert main([str(a), str(tmp_path / "missing.jsonl")]) == 2
    assert "missing.jsonl is not a file" in capsys.readouterr().err
