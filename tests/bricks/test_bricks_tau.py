"""Task encoding tau and skill sets."""

from hypothesis import given, settings, strategies as st

from brickcraft.bricks import Brick, Tau, get_skill_set, skill_name

types = st.sampled_from(["duplo_2x2", "duplo_2x4"])
pos = st.tuples(st.integers(0, 20), st.integers(0, 20), st.integers(0, 10))


@settings(max_examples=60, deadline=None)
@given(types, pos, st.integers(0, 3), types, pos, st.integers(0, 3))
def test_tau_round_trip(rt, rp, rr, tt, tp, tr):
    ref = Brick.make("r", rt, rp, rr)
    tgt = Brick.make("t", tt, tp, tr)
    tau = Tau.between(ref, tgt)
    assert tau.apply(ref) == (tgt.pos, tgt.rot)
    six = tau.paper()
    assert len(six) == 6 and six[4] == int(ref.type.shape == "2x4") and six[5] == int(tgt.type.shape == "2x4")
    back = Tau.from_paper(six)
    assert back.vector == tau.vector and back.ref_shape == tau.ref_shape and back.tgt_shape == tau.tgt_shape


def test_paper_encoding_examples():
    ref = Brick.make("r", "duplo_2x4", (0, 0, 0))
    beside = Brick.make("t", "duplo_2x2", (4, 0, 0))
    assert Tau.between(ref, beside).paper() == [4, 0, 0, 0, 1, 0]
    assert Tau.from_paper([1, 0, 1, 0]).vector == (1, 0, 1, 0)


def test_paper_skill_set_members():
    paper = get_skill_set("paper")
    a = Brick.make("a", "duplo_2x2", (0, 0, 0))
    assert paper.allows(a, Brick.make("b", "duplo_2x2", (0, 0, 1)))       # stack
    assert paper.allows(a, Brick.make("b", "duplo_2x2", (1, 0, 1)))       # stack offset +x
    assert paper.allows(a, Brick.make("b", "duplo_2x2", (2, 0, 0)))       # beside +x
    assert not paper.allows(a, Brick.make("b", "duplo_2x2", (-2, 0, 0)))  # beside -x is not a paper skill
    assert not paper.allows(a, Brick.make("b", "duplo_2x2", (-1, 0, 1)))
    assert not paper.allows(a, Brick.make("b", "duplo_2x2", (3, 0, 0)))   # does not touch
    # a 2x2 turned a quarter is the same placement (symmetric shape)
    assert paper.allows(a, Brick.make("b", "duplo_2x2", (0, 0, 1), rot=1))
    wide = Brick.make("w", "duplo_2x4", (0, 0, 0))
    assert paper.allows(wide, Brick.make("b", "duplo_2x2", (4, 0, 0)))
    assert paper.allows(wide, Brick.make("b", "duplo_2x2", (0, 0, 1)))
    assert paper.allows(a, Brick.make("b", "duplo_2x4", (0, 0, 1)))
    assert Tau(0, 0, 1, 0) in paper and Tau(5, 0, 0, 0) not in paper


def test_general_skill_set_is_geometric():
    general = get_skill_set("general")
    a = Brick.make("a", "duplo_2x2", (4, 4, 1))
    assert general.allows(a, Brick.make("b", "duplo_2x2", (2, 4, 1)))     # abuts on -x
    assert general.allows(a, Brick.make("b", "duplo_2x4", (3, 3, 2), 1))  # interlocks above
    assert general.allows(a, Brick.make("b", "duplo_2x2", (5, 5, 0)))     # interlocks below
    assert not general.allows(a, Brick.make("b", "duplo_2x2", (6, 6, 1)))  # corner touch only
    assert not general.allows(a, Brick.make("b", "duplo_2x2", (4, 4, 3)))
    assert len(general.taus) > len(get_skill_set("paper").taus)


def test_skill_names():
    assert skill_name(Tau(0, 0, 1, 0)) == "stack"
    assert skill_name(Tau(1, 0, 1, 0)) == "stack_offset"
    assert skill_name(Tau(2, 0, 0, 0)) == "beside"


def test_world_pose_helpers():
    import math

    from brickcraft.bricks.geometry import brick_center_m, brick_yaw_rad

    b = Brick.make("b", "duplo_2x4", (1, 2, 3), rot=1)
    cx, cy, cz = brick_center_m(b)
    assert math.isclose(cx, 2 * 0.016) and math.isclose(cy, 4 * 0.016) and math.isclose(cz, 3.5 * 0.0192)
    assert math.isclose(brick_yaw_rad(b), math.pi / 2)
