"""Stability LP: the StableLego oracle verdicts and hand-built cantilevers."""

import math
from pathlib import Path

import pytest

from brickcraft.bricks import Brick, Structure
from brickcraft.bricks.io import load_design
from brickcraft.reasoning.stability import analyze_stability, is_stable

DATA = Path(__file__).parent / "data"
VERDICTS = {"stair_19": True, "stair_20": False, "stair_20_good": True, "stick_light": True,
            "stick_heavy": False, "stick_heavy_good": True, "external_weight_good": True,
            "external_weight_fail": False}


@pytest.mark.parametrize("name,stable", sorted(VERDICTS.items()))
def test_stablelego_verdicts(name, stable):
    s = load_design(DATA / f"{name}.json")
    r = analyze_stability(s)
    assert r.status == "ok"
    assert r.stable is stable, f"{name}: max utilization {r.max_utilization:.3f}"
    assert set(r.stress) == set(s.ids)
    assert max(r.stress.values()) == pytest.approx(r.max_utilization, rel=1e-6, abs=1e-9)


def _duplo_cantilever(n: int) -> Structure:
    """A 2x2 on the baseplate with ``n`` 2x4s stepping out two studs per layer."""
    bricks = [Brick.make("base", "duplo_2x2", (0, 0, 0))]
    bricks += [Brick.make(f"c{i}", "duplo_2x4", (2 * i, 0, i + 1)) for i in range(n)]
    return Structure(tuple(bricks), (48, 24), f"cantilever_{n}")


def test_cantilever_past_capacity_collapses_and_shortened_holds():
    long, short = analyze_stability(_duplo_cantilever(9)), analyze_stability(_duplo_cantilever(5))
    assert not long.stable and long.max_utilization > 1
    assert short.stable and short.max_utilization < 1
    # the most stressed joint is at the root of the cantilever
    assert max(long.stress, key=long.stress.get) in ("base", "c0", "c1")


def test_floating_brick_collapses():
    s = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)), Brick.make("f", "duplo_2x2", (5, 0, 1))), (24, 24))
    r = analyze_stability(s)
    assert not r.stable and r.status == "floating" and math.isinf(r.stress["f"]) and r.stress["a"] == 0


def test_supported_stack_is_unstressed_and_heavier_load_raises_stress():
    tower = Structure(tuple(Brick.make(f"t{i}", "duplo_2x2", (0, 0, i)) for i in range(5)), (24, 24))
    assert is_stable(tower)
    assert analyze_stability(tower).max_utilization < 1e-6
    one = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)), Brick.make("b", "duplo_2x2", (1, 0, 1))), (24, 24))
    two = one.with_brick(Brick.make("c", "duplo_2x2", (2, 0, 2)))
    assert analyze_stability(two).max_utilization > analyze_stability(one).max_utilization > 0
