"""The design-file fuzzers' shared text mutator (tests only)."""

from __future__ import annotations

import random
from typing import Sequence


def mutate(rng: random.Random, text: str, snippets: Sequence[str], max_edits: int = 4) -> str:
    """``text`` after 1..``max_edits`` random edits: a cut, an inserted snippet, a repeated span, random
    characters over a span, or the lines shuffled."""
    for _ in range(rng.randint(1, max_edits)):
        i, j = sorted(rng.randrange(len(text) + 1) for _ in range(2))
        op = rng.randrange(5)
        if op == 0:
            text = text[:i] + text[j:]
        elif op == 1:
            text = text[:i] + rng.choice(list(snippets)) + text[i:]
        elif op == 2:
            text = text[:i] + text[i:j] * rng.randint(2, 3) + text[j:]
        elif op == 3:
            text = text[:i] + "".join(chr(rng.randrange(1, 0x3000)) for _ in range(rng.randint(1, 4))) + text[j:]
        else:
            lines = text.split("\n")
            rng.shuffle(lines)
            text = "\n".join(lines)
    return text
