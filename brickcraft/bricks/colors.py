"""Brick colour names, their LDraw colour codes and RGB values (0..1) for pictures.

The mapping to LDraw codes: a name of :data:`COLORS` is its code; any other LDraw code ``N`` (``0 <= N <=
0x2FFFFFF``, direct colours ``0x2RRGGBB`` included) is the name ``ldraw_N`` (decimal, no leading zeros), drawn
grey; codes 16 and 24 (main / edge colour) at the top of a file mean the brick type's default colour. Any other
colour (a negative or fractional code, a name outside this vocabulary) is an error when a design loads.
"""

from __future__ import annotations

import difflib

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


# the largest LDraw code accepted: direct colours are 0x2RRGGBB
MAX_LDRAW_CODE = 0x2FFFFFF
# LDraw's "main colour" and "edge colour": inherited from the parent, never a colour of their own
INHERITED_CODES = (16, 24)


def check_color(name: str) -> str | None:
    """Why ``name`` is not a colour of the vocabulary above, or None when it is."""
    if name in COLORS:
        return None
    if len(name) > 60:
        return f"unknown colour {name[:57]!r}... (known: {', '.join(COLORS)}, or ldraw_<code>)"
    if name.startswith("ldraw_"):
        digits = name[6:]
        if not (digits.isascii() and digits.isdigit()) or (len(digits) > 1 and digits[0] == "0") \
                or len(digits) > 9:
            return f"colour {name!r}: write ldraw_<code> with a decimal LDraw code"
        code = int(digits)
        if code in _BY_CODE:
            return f"colour {name!r} is LDraw code {code}: write {_BY_CODE[code]!r}"
        if code in INHERITED_CODES or code > MAX_LDRAW_CODE:
            return f"colour {name!r}: {code} is not a brick colour code (0..{MAX_LDRAW_CODE:#x}, not 16 or 24)"
        return None
    near = difflib.get_close_matches(name, list(COLORS), n=3)
    hint = f"; did you mean {', '.join(near)}?" if near else ""
    return f"unknown colour {name!r}{hint} (known: {', '.join(COLORS)}, or ldraw_<code>)"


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
