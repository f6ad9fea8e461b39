"""Brick types: footprints, sizes, masses and LDraw parts.

Units: footprint in studs (length along x, width along y, at rot 0); sizes in metres; mass in kg.
"""

from __future__ import annotations

from dataclasses import dataclass

DUPLO_PITCH_M = 0.016
DUPLO_HEIGHT_M = 0.0192
SYSTEM_PITCH_M = 0.008
SYSTEM_HEIGHT_M = 0.0096


@dataclass(frozen=True)
class BrickType:
    """One kind of brick.

    Attributes:
        name: registry key, e.g. ``duplo_2x2``.
        length: studs along x at rot 0.
        width: studs along y at rot 0.
        pitch_m: stud pitch in metres.
        height_m: body height in metres (one layer).
        mass_kg: brick mass.
        ldraw_part: LDraw part file, e.g. ``3437.dat``.
        color: default colour name.
        family: ``duplo`` or ``system``; bricks of different families never connect.
    """

    name: str
    length: int
    width: int
    pitch_m: float
    height_m: float
    mass_kg: float
    ldraw_part: str
    color: str = "red"
    family: str = "duplo"

    def footprint(self, rot: int) -> tuple[int, int]:
        """Footprint (dx, dy) in studs after ``rot`` quarter turns; odd turns swap it."""
        return (self.width, self.length) if rot % 2 else (self.length, self.width)

    @property
    def shape(self) -> str:
        """Shape label as the paper writes it, e.g. ``2x4`` (width x length)."""
        return f"{self.width}x{self.length}"

    @property
    def size_m(self) -> tuple[float, float, float]:
        """Body size (x, y, z) in metres at rot 0."""
        return (self.length * self.pitch_m, self.width * self.pitch_m, self.height_m)


# Measured system-brick masses in kg (the StableLego brick library's values where it has the shape; the
# others interpolated by stud count at about 0.29 g per stud).
_SYSTEM_MASS_KG = {(1, 1): 0.00043, (1, 2): 0.00081, (1, 3): 0.00117, (1, 4): 0.00157, (1, 6): 0.00228,
                   (1, 8): 0.00303, (2, 2): 0.00115, (2, 3): 0.00170, (2, 4): 0.00216, (2, 6): 0.00323}


def _system(w: int, l: int, part: str) -> BrickType:
    return BrickType(f"system_{w}x{l}", l, w, SYSTEM_PITCH_M, SYSTEM_HEIGHT_M, _SYSTEM_MASS_KG[(w, l)], part,
                     "red", "system")


BRICK_TYPES: dict[str, BrickType] = {
    # Duplo 2x2 (3437) weighs about 8 g, 2x4 (3011) about 15 g.
    "duplo_2x2": BrickType("duplo_2x2", 2, 2, DUPLO_PITCH_M, DUPLO_HEIGHT_M, 0.008, "3437.dat", "yellow", "duplo"),
    "duplo_2x4": BrickType("duplo_2x4", 4, 2, DUPLO_PITCH_M, DUPLO_HEIGHT_M, 0.015, "3011.dat", "red", "duplo"),
    **{bt.name: bt for bt in [
        _system(1, 1, "3005.dat"), _system(1, 2, "3004.dat"), _system(1, 3, "3622.dat"),
        _system(1, 4, "3010.dat"), _system(1, 6, "3009.dat"), _system(1, 8, "3008.dat"),
        _system(2, 2, "3003.dat"), _system(2, 3, "3002.dat"), _system(2, 4, "3001.dat"),
        _system(2, 6, "2456.dat"),
    ]},
    # StableLego's external weight: a 2x2 system brick of 0.2 kg (its library id 1).
    "system_2x2_weight": BrickType("system_2x2_weight", 2, 2, SYSTEM_PITCH_M, SYSTEM_HEIGHT_M, 0.2, "3003.dat",
                                   "black", "system"),
}


def get_brick_type(name: str) -> BrickType:
    """Look up a brick type by name, with a clear error naming the known ones."""
    try:
        return BRICK_TYPES[name]
    except KeyError:
        import difflib

        near = difflib.get_close_matches(name, BRICK_TYPES, n=3)
        hint = f" (did you mean {', '.join(near)}?)" if near else ""
        raise KeyError(f"unknown brick type {name!r}{hint}; known: {', '.join(sorted(BRICK_TYPES))}") from None
