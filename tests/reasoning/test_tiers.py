"""Benchmark tiers (brickcraft.reasoning.tiers): reproducibility, validity of every design, the CLI, the
committed evaluation set. Validity is checked here with its own code, not through the generator's checker."""

from pathlib import Path

import pytest

from brickcraft.bricks.io import load_design
from brickcraft.bricks.model import Brick, Structure
from brickcraft.reasoning.stability import analyze_stability
from brickcraft.reasoning.tiers import (TIERS, design_problems, generate_design, generate_tier, main,
                                        write_tier_set)

ROOT = Path(__file__).resolve().parents[2]
COLORS = {"red", "blue", "green", "yellow"}
RANGES = {1: (2, 2), 2: (3, 5), 3: (3, 12), 4: (6, 14)}


def _rect(b: Brick) -> tuple[int, int, int, int]:
    dx, dy = b.footprint
    return b.pos[0], b.pos[1], b.pos[0] + dx, b.pos[1] + dy


def _overlap(a: Brick, b: Brick) -> bool:
    ra, rb = _rect(a), _rect(b)
    return ra[0] < rb[2] and rb[0] < ra[2] and ra[1] < rb[3] and rb[1] < ra[3]


def _side_touch(a: Brick, b: Brick) -> bool:
    ra, rb = _rect(a), _rect(b)
    sx, sy = max(rb[0] - ra[2], ra[0] - rb[2]), max(rb[1] - ra[3], ra[1] - rb[3])
    return (sx == 0 and sy < 0) or (sy == 0 and sx < 0)


def _on(upper: Brick, lower: Brick) -> bool:
    return upper.pos[2] == lower.pos[2] + 1 and _overlap(upper, lower)


def assert_valid(s: Structure, tier: int) -> None:
    """The rules of a tier design, checked independently of the generator."""
    bricks = list(s.bricks)
    lo, hi = RANGES[tier]
    assert lo <= len(bricks) <= hi, s.name
    cells = set()
    for b in bricks:
        assert b.type.name in ("duplo_2x2", "duplo_2x4") and b.color in COLORS and b.rot in (0, 1), (s.name, b)
        assert 0 <= b.pos[2] <= 4, (s.name, b)
        x0, y0, x1, y1 = _rect(b)
        assert x0 >= 0 and y0 >= 0 and x1 <= 12 and y1 <= 12, (s.name, b)
        assert not (b.cells & cells), f"{s.name}: {b.id} overlaps"
        cells |= b.cells
        if b.pos[2] > 0:
            assert any(_on(b, o) for o in bricks), f"{s.name}: {b.id} has no stud below"
    # one connected structure: stud interlocks and side contacts
    seen, todo = {0}, [0]
    while todo:
        a = bricks[todo.pop()]
        for j, b in enumerate(bricks):
            if j not in seen and (_on(a, b) or _on(b, a) or (a.pos[2] == b.pos[2] and _side_touch(a, b))):
                seen.add(j)
                todo.append(j)
    assert len(seen) == len(bricks), f"{s.name}: not connected"
    # the whole design and every bottom-up build prefix stand (the min-max LP, not only the verdict)
    order = sorted(bricks, key=lambda b: b.pos[2])
    assert [b.id for b in order] == [b.id for b in bricks], "bricks are listed in build order"
    for k in range(1, len(order) + 1):
        r = analyze_stability(Structure(tuple(order[:k]), s.baseplate, s.name))
        assert r.stable, f"{s.name}: prefix of {k} bricks not stable (u = {r.max_utilization})"
    layers = sorted({b.pos[2] for b in bricks})
    if tier in (1, 2):
        assert layers == list(range(len(bricks))), f"{s.name}: not a stack"
    else:
        assert len(layers) >= 2
    if tier == 3:
        def beside(axis: int) -> bool:
            return any(a.pos[2] == b.pos[2] and (_rect(a)[axis + 2] <= _rect(b)[axis] or
                                                 _rect(b)[axis + 2] <= _rect(a)[axis])
                       for i, a in enumerate(bricks) for b in bricks[i + 1:])
        assert beside(0) and beside(1), f"{s.name}: not spread along x and y"
    if tier == 4:
        assert any(sum(_on(b, o) for o in bricks) >= 2 for b in bricks), f"{s.name}: nothing on two supports"


@pytest.mark.parametrize("tier", [1, 2, 3, 4])
def test_every_design_is_valid(tier):
    designs = generate_tier(tier, 7, 10)
    assert [d.name for d in designs] == [f"t{tier}_s7_{i:03d}" for i in range(10)]
    for d in designs:
        assert_valid(d, tier)
        assert design_problems(d, tier) == []


@pytest.mark.parametrize("tier", [1, 2, 3, 4])
def test_same_seed_same_designs_other_seed_other_designs(tier):
    a, b = generate_tier(tier, 11, 6), generate_tier(tier, 11, 6)
    assert a == b
    c = generate_tier(tier, 12, 6)
    assert [d.bricks for d in a] != [d.bricks for d in c]
    assert len({d.bricks for d in a}) > 1, "designs of one set differ"
    # design i comes from its own seed: it does not depend on how many are asked for
    assert generate_tier(tier, 11, 3)[2] == a[2] == generate_design(tier, 11, 2)


def test_sizes_cover_the_tier_ranges():
    sizes = {t: {len(d) for d in generate_tier(t, 3, 25)} for t in (2, 3, 4)}
    assert sizes[2] == {3, 4, 5}
    assert min(sizes[3]) <= 4 and max(sizes[3]) >= 10
    assert min(sizes[4]) <= 8 and max(sizes[4]) >= 12


def test_checker_names_broken_designs():
    def s(*bricks):
        return Structure(tuple(Brick.make(*b) for b in bricks), (12, 12), "x")

    ok = ("b1", "duplo_2x4", (0, 0, 0), 0, "red")
    assert design_problems(s(ok, ("b2", "duplo_2x2", (1, 0, 1), 0, "blue")), 1) == []
    assert any("overlap" in p for p in design_problems(s(ok, ("b2", "duplo_2x2", (2, 0, 0), 0, "red"))))
    assert any("no stud" in p for p in design_problems(s(ok, ("b2", "duplo_2x2", (5, 0, 1), 0, "red"))))
    assert any("connected" in p for p in design_problems(s(ok, ("b2", "duplo_2x2", (6, 6, 0), 0, "red"))))
    assert any("region" in p for p in design_problems(s(("b1", "duplo_2x4", (10, 0, 0), 0, "red"))))
    assert any("colour" in p for p in design_problems(s(("b1", "duplo_2x4", (0, 0, 0), 0, "white"))))
    assert any("tier 2" in p for p in design_problems(s(ok), 2))


def test_write_and_cli(tmp_path, capsys):
    paths = write_tier_set(tmp_path / "a", 3, 5, 4)
    assert [p.name for p in paths] == [f"t3_s5_{i:03d}.yaml" for i in range(4)]
    assert [load_design(p) for p in paths] == generate_tier(3, 5, 4)
    out = tmp_path / "b"
    assert main(["--tier", "2", "--seed", "5", "--count", "3", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.glob("*.yaml")) == [f"t2_s5_{i:03d}.yaml" for i in range(3)]
    for p in out.glob("*.yaml"):
        assert_valid(load_design(p), 2)
    capsys.readouterr()
    (tmp_path / "file").write_text("x")
    bad = [["--tier", "0", "--out", str(out)], ["--tier", "5", "--out", str(out)],
           ["--tier", "1", "--count", "0", "--out", str(out)], ["--tier", "1", "--count", "-2", "--out", str(out)],
           ["--tier", "1", "--seed", "-1", "--out", str(out)], ["--tier", "x", "--out", str(out)],
           ["--tier", "1"], [], ["--tier", "1", "--out", str(tmp_path / "file")],
           ["--tier", "1", "--out", str(out), "--bogus"]]
    for argv in bad:
        assert main(argv) == 2, argv
        err = capsys.readouterr().err.strip()
        assert len(err.splitlines()) == 1 and err.startswith("error:") and "Traceback" not in err, argv
    with pytest.raises(ValueError):
        generate_tier(5, 0, 1)
    with pytest.raises(ValueError):
        generate_tier(1, 0, 0)


@pytest.mark.parametrize("tier", sorted(TIERS))
def test_committed_set_is_the_generator_output(tier):
    """designs/tiers/tierN holds exactly what `--seed 2026 --count 25` writes (designs/tiers/README.md)."""
    files = sorted((ROOT / "designs" / "tiers" / f"tier{tier}").glob("*.yaml"))
    assert [p.stem for p in files] == [f"t{tier}_s2026_{i:03d}" for i in range(25)]
    assert [load_design(p) for p in files] == generate_tier(tier, 2026, 25)
    for p in files:
        assert_valid(load_design(p), tier)
