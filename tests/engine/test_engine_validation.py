"""Every validation error is reported before anything runs, naming the node, the port or key, and fixes."""

from __future__ import annotations

import pytest

from brickcraft.engine import (MapNode, Pipeline, RecipeInvalid, StageNode, compose, load_recipe, validate_recipe)


def _errors(project, body: str, overrides=()) -> list[str]:
    path = project("recipes/r.yaml", body)
    with pytest.raises(RecipeInvalid) as ei:
        load_recipe(path, list(overrides))
    return [str(e) for e in ei.value.errors]


def test_valid_recipe_has_no_errors(project):
    path = project("recipes/ok.yaml", """
        pipeline:
          make: {stage: enginetest.make, config: {n: 3}}
          total: {stage: enginetest.total, in: {blob: make.blob}}
    """)
    assert validate_recipe(compose(path)) == []


def test_missing_input(project):
    errs = _errors(project, """
        pipeline:
          make: {stage: enginetest.make}
          total: {stage: enginetest.total}
    """)
    assert len(errs) == 1
    assert "total: in.blob: missing input binding" in errs[0]
    assert "candidates: make.blob" in errs[0]


def test_optional_input_may_stay_unbound(project):
    path = project("recipes/ok.yaml", """
        pipeline:
          items: {stage: enginetest.items}
          draws:
            map: {over: items.items, item: i}
            body: {d: {stage: enginetest.draw, in: {item: i}}}
            out: {values: d.value}
    """)
    assert validate_recipe(compose(path)) == []


def test_type_mismatch(project):
    errs = _errors(project, """
        pipeline:
          make: {stage: enginetest.make}
          text: {stage: enginetest.text, in: {text: make.blob}}
    """)
    assert errs == ["text: in.text: type mismatch: expects str, but 'make.blob' gives Blob"]


def test_literal_type_mismatch(project):
    errs = _errors(project, """
        pipeline:
          text: {stage: enginetest.text, in: {text: {value: 3}}}
    """)
    assert "text: in.text: type mismatch: expects str, got literal int 3" in errs[0]


def test_unknown_node_and_port(project):
    errs = _errors(project, """
        pipeline:
          make: {stage: enginetest.make}
          t1: {stage: enginetest.total, in: {blob: mkae.blob}}
          t2: {stage: enginetest.total, in: {blob: make.blb}}
          t3: {stage: enginetest.total, in: {blob: make.blob, extra: make.blob}}
    """)
    assert any("t1: in.blob: reference 'mkae.blob' to unknown node 'mkae' (did you mean 'make'?)" in e for e in errs)
    assert any("t2: in.blob: node 'make' has no output 'blb' (did you mean 'blob'?)" in e for e in errs)
    assert any("t3: in.extra: stage 'enginetest.total' has no input 'extra'" in e for e in errs)


def test_unknown_option_lists_the_group_folder(project):
    project("stages/maker/small.yaml", "_stage_: enginetest.make\nn: 2\n")
    project("stages/maker/large.yaml", "_stage_: enginetest.make\nn: 200\n")
    path = project("recipes/r.yaml", """
        defaults: [{maker: small}, _self_]
        pipeline:
          make: {uses: maker}
    """)
    with pytest.raises(RecipeInvalid) as ei:
        load_recipe(path, ["maker=lage"])
    msg = str(ei.value.errors[0])
    assert "unknown option 'lage' for 'maker' (did you mean 'large'?)" in msg
    assert "options in stages/maker/: large, small" in msg


def test_unknown_override_key_names_the_nearest_keys(project):
    project("stages/maker/small.yaml", "_stage_: enginetest.make\nn: 2\n")
    path = project("recipes/r.yaml", """
        defaults: [{maker: small}, _self_]
        pipeline:
          make: {uses: maker}
    """)
    with pytest.raises(RecipeInvalid) as ei:
        load_recipe(path, ["maker.nn=3"])
    msg = str(ei.value.errors[0])
    assert "unknown config key 'nn' in maker (did you mean 'n'?)" in msg and "+maker.nn=" in msg
    with pytest.raises(RecipeInvalid) as ei:
        load_recipe(path, ["makr.n=3"])
    assert "unknown config key 'makr' in the recipe (did you mean 'maker'?)" in str(ei.value.errors[0])


def test_uses_without_selected_option(project):
    project("stages/maker/small.yaml", "_stage_: enginetest.make\nn: 2\n")
    errs = _errors(project, """
        pipeline:
          make: {uses: maker}
    """)
    assert "make: uses: no option of 'maker' is selected" in errs[0]
    assert "small" in errs[0]


def test_unknown_stage_name(project):
    errs = _errors(project, """
        pipeline:
          make: {stage: enginetest.mkae}
    """)
    assert errs[0].startswith("make: stage: unknown stage 'enginetest.mkae' (did you mean 'enginetest.make'")
    assert "registered 'enginetest.*' stages: " in errs[0] and "enginetest.total" in errs[0]
    errs = _errors(project, """
        pipeline:
          make: {stage: nokind.thing}
    """)
    assert "registered kinds: " in errs[0] and "util" in errs[0]


def test_unknown_config_key_and_bad_value(project):
    errs = _errors(project, """
        pipeline:
          make: {stage: enginetest.make, config: {lable: x, n: "four"}}
    """)
    assert any("make: config.lable: unknown config key for stage 'enginetest.make' (did you mean 'label'" in e
               for e in errs)
    assert any("make: config.n: expects int, got str 'four'" in e for e in errs)


def test_unknown_key_in_option_file(project):
    project("stages/maker/odd.yaml", "_stage_: enginetest.make\nsacle: 2.0\n")
    errs = _errors(project, """
        defaults: [{maker: odd}, _self_]
        pipeline:
          make: {uses: maker}
    """)
    assert "make: config.sacle: unknown config key" in errs[0] and "did you mean 'scale'" in errs[0]


def test_cycle_is_named(project):
    errs = _errors(project, """
        pipeline:
          a: {stage: enginetest.use_handle, in: {handle: b.handle}}
          b: {stage: enginetest.handle}
          x: {stage: enginetest.step, in: {x: y.x, goal: {value: 1.0}}}
          y: {stage: enginetest.step, in: {x: x.x, goal: {value: 1.0}}}
    """)
    assert any("pipeline: cycle: x -> y -> x" in e for e in errs)


def test_target_is_refused_everywhere(project):
    errs = _errors(project, """
        pipeline:
          evil: {_target_: os.system, config: {command: ls}}
          evil2: {stage: "os:system"}
          evil3: {stage: subprocess.run}
          make: {stage: enginetest.make, config: {label: {_target_: builtins.eval}}}
    """)
    joined = "\n".join(errs)
    assert "evil: _target_: '_target_' is refused: only registered stages may be instantiated from a recipe" in joined
    assert "evil2: stage: 'os:system' looks like an import path and is refused" in joined
    assert "evil3: stage: 'subprocess.run' looks like an import path and is refused" in joined
    assert "make: config.label._target_: '_target_' is refused" in joined


def test_target_in_option_file_is_refused(project):
    project("stages/maker/bad.yaml", "_stage_: os.system\n")
    errs = _errors(project, """
        defaults: [{maker: bad}, _self_]
        pipeline:
          make: {uses: maker}
    """)
    assert "make: stage: 'os.system' (from option 'maker/bad') looks like an import path and is refused" in errs[0]


def test_all_errors_reported_at_once(project):
    errs = _errors(project, """
        pipeline:
          make: {stage: enginetest.make, config: {nn: 1}}
          total: {stage: enginetest.total}
          text: {stage: enginetest.text, in: {text: make.blob}}
    """)
    assert len(errs) == 3


def test_map_and_loop_bodies_are_validated():
    p = Pipeline({
        "items": {"stage": "enginetest.items"},
        "m": {"map": {"over": "items.items", "item": "i"}, "in": {"off": "items.items"},
              "body": {"d": {"stage": "enginetest.draw", "in": {"item": "i", "offset": "off"}}},
              "out": {"v": "d.valu"}},
        "lp": {"loop": {"until": "s.x", "max_cycles": 5}, "in": {"x": {"value": 0.0}, "goal": {"value": 1.0}},
               "carry": {"x": "s.x", "y": "s.x"},
               "body": {"s": {"stage": "enginetest.step", "in": {"x": "x", "goal": "gaol"}}}},
        "bad_over": {"map": {"over": "lp.cycles"}, "body": {"t": {"stage": "enginetest.items"}}, "out": {}},
    })
    errs = [str(e) for e in p.validate()]
    joined = "\n".join(errs)
    assert "m/d: in.offset: type mismatch: expects float, but 'off' gives list[int]" in joined
    assert "m: out.v: node 'd' has no output 'valu' (did you mean 'value'?)" in joined
    assert "lp: loop.until: type mismatch: expects bool, but 's.x' gives float" in joined
    assert "lp: carry.y: carried name 'y' must also be an 'in' name" in joined
    assert "lp/s: in.goal: unknown name 'gaol' (did you mean 'goal'?)" in joined
    assert "bad_over: map.over: 'lp.cycles' gives int, not a list to map over" in joined


def test_map_output_is_a_typed_list():
    p = Pipeline({
        "items": StageNode("enginetest.items"),
        "m": MapNode(over="items.items", item="i", body={"d": StageNode("enginetest.draw", inputs={"item": "i"})},
                     out={"v": "d.value"}),
        "mean": StageNode("enginetest.mean", inputs={"values": "m.v"}),
        "text": StageNode("enginetest.text", inputs={"text": "m.v"}),
    })
    errs = [str(e) for e in p.validate()]
    assert errs == ["text: in.text: type mismatch: expects str, but 'm.v' gives list[float]"]
