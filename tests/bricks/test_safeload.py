"""brickcraft.safeload: YAML / JSON without aliases, duplicate keys or surprises, with the line in every message."""

import pytest

from brickcraft.safeload import MAX_EXPANDED_NODES, SafeLoadError, load_json, load_yaml, load_yaml_file


def _laughs(levels: int = 9) -> str:
    lines = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    names = "abcdefghijklmnop"
    for p, c in zip(names[:levels - 1], names[1:levels]):
        lines.append(f"{c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def test_duplicate_yaml_key_names_key_and_lines():
    with pytest.raises(SafeLoadError) as ei:
        load_yaml("a: 1\nb:\n  c: 2\n  d: 3\n  c: 4\n", "f.yaml")
    e = ei.value
    assert isinstance(e, ValueError) and (e.source, e.line, e.key) == ("f.yaml", 5, "c")
    assert str(e) == "f.yaml: line 5: duplicate key 'c' (first at line 3)"
    # keys that are equal once loaded collide as well (1 and 1.0 would overwrite each other in a dict)
    with pytest.raises(SafeLoadError, match="duplicate key"):
        load_yaml("{1: a, 1.0: b}")


def test_yaml_merge_keys_still_work_without_aliases():
    assert load_yaml("c: {<<: {x: 1, y: 1}, y: 2}") == {"c": {"x": 1, "y": 2}}


def test_anchors_and_aliases_refused_by_default():
    with pytest.raises(SafeLoadError, match=r"line 2: YAML anchor &x is not allowed"):
        load_yaml("a: 1\nb: &x [1, 2]\nc: *x\n", "f.yaml")
    with pytest.raises(SafeLoadError, match=r"alias \*x"):
        load_yaml("c: *x\n")


def test_allowed_aliases_are_capped_and_never_recursive():
    assert load_yaml("a: &a [1]\nb: *a\n", allow_aliases=True) == {"a": [1], "b": [1]}
    with pytest.raises(SafeLoadError, match=f"expand to more than {MAX_EXPANDED_NODES} nodes"):
        load_yaml(_laughs(), "bomb.yaml", allow_aliases=True)
    with pytest.raises(SafeLoadError, match="recursive YAML alias"):
        load_yaml("a: &a [*a]\n", allow_aliases=True)


def test_yaml_tags_syntax_depth_and_numbers_are_one_error():
    for text, needle in [("!!python/object/apply:os.system [ls]", "could not determine a constructor"),
                         ("a: [1,\n", "line 2: not valid YAML"),
                         ("a: 1\n---\nb: 2\n", "expected a single document"),
                         ("[" * 5000 + "]" * 5000, "not valid YAML"),
                         ("a: " + "9" * 5000, "not valid YAML: ValueError")]:
        with pytest.raises(SafeLoadError, match=needle):
            load_yaml(text, "f.yaml")


def test_yaml_bom_bytes_and_empty_document():
    assert load_yaml("\ufeffa: 1\n") == {"a": 1}
    assert load_yaml("\ufeffa: 1\n".encode("utf-8")) == {"a": 1}
    assert load_yaml("") is None
    with pytest.raises(SafeLoadError, match="not UTF-8"):
        load_yaml(b"a: \xff\n")


def test_plain_keys_keep_scalars_as_written():
    doc = load_yaml("id: 0012\nx: {id: yes, n: yes, id2: null}\nname: 'a b'\n", plain_keys={"id", "name"})
    assert doc == {"id": "0012", "x": {"id": "yes", "n": True, "id2": None}, "name": "a b"}


def test_max_nodes_stops_a_large_document():
    assert load_yaml("[1, 2]", max_nodes=3) == [1, 2]
    with pytest.raises(SafeLoadError, match="more than 3 YAML nodes"):
        load_yaml("[1, 2, 3]", max_nodes=3)


def test_json_duplicate_keys_name_key_and_line():
    with pytest.raises(SafeLoadError) as ei:
        load_json('{"a": 1,\n "b": [{"x": 1},\n  {"x": 2,\n   "x": 3}]}', "m.json")
    assert (ei.value.line, ei.value.key) == (4, "x")
    assert str(ei.value) == "m.json: line 4: duplicate key 'x' (first at line 3)"


def test_json_bom_syntax_and_depth():
    assert load_json('\ufeff{"a": 1}') == {"a": 1}
    with pytest.raises(SafeLoadError, match=r"m.json: line 2: not valid JSON: Expecting value"):
        load_json('{"a":\n}', "m.json")
    with pytest.raises(SafeLoadError, match="nested too deeply"):
        load_json("[" * 100_000 + "]" * 100_000)


def test_file_helpers_name_the_file(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_bytes(b"\xef\xbb\xbfk: [1]\nk: 2\n")
    with pytest.raises(SafeLoadError, match=r"x.yaml: line 2: duplicate key 'k'"):
        load_yaml_file(p)
    with pytest.raises(SafeLoadError, match="cannot read"):
        load_yaml_file(tmp_path / "missing.yaml")
