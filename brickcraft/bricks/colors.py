"""Brick colour names, their LDraw colour codes and RGB values (0..1) for pictures."""

from __future__ import annotations

# name: (LDraw code, (r, g, b))
COLORS: dict[str, tuple[int, tuple[float, float, float]]] = {
    "black": (0, (0.11, 0.11, 0.11)),
    "blue": (1, (0.0, 0.33, 0.75)),
    "green": (2, (0.0, 0.52, 0.25)),
    "dark_turquoise": (3, (0.0, 0.56, 0.61)),
    "red": (4, (0.79, 0.10, 0.04)),
    "dark_pink": (5, (0.78, 0.44, 0.63)),
    "brown": (6, (0.35, 0.22, 0.10)),
    "light_grey": (7, (0.61, 0.63, 0.60)),
    "dark_grey": (8, (0.43, 0.43, 0.36)),
    "light_blue": (9, (0.71, 0.82, 0.89)),
    "bright_green": (10, (0.29, 0.62, 0.29)),
    "pink": (13, (0.99, 0.59, 0.78)),
    "yellow": (14, (0.98, 0.79, 0.0)),
    "white": (15, (0.96, 0.96, 0.96)),
    "tan": (19, (0.89, 0.80, 0.60)),
    "purple": (22, (0.51, 0.0, 0.48)),
    "orange": (25, (1.0, 0.50, 0.0)),
    "lime": (27, (0.65, 0.79, 0.05)),
    "azure": (322, (0.21, 0.68, 0.85)),
}

_BY_CODE = {code: name for name, (code, _) in COLORS.items()}


def ldraw_code(name: str) -> int:
    """LDraw colour code of a colour name (``ldraw_<code>`` names round-trip; unknown names give 16)."""
    if name in COLORS:
        return COLORS[name][0]
    if name.startswith("ldraw_") and name[6:].isdigit():
        return int(name[6:])
    return 16


def color_name(code: int) -> str:
    """Colour name of an LDraw code (``ldraw_<code>`` when it has none here)."""
    return _BY_CODE.get(code, f"ldraw_{code}")


def rgb(name: str) -> tuple[float, float, float]:
    """RGB (0..1) of a colour name; grey for unknown names."""
    if name in COLORS:
        return COLORS[name][1]
    return (0.6, 0.6, 0.6)
