"""Where the repository's files are: the repository root and each package's committed weights.

Below every layer (it imports nothing from brickcraft), so any module may use it. Recipes name inputs relative
to the repository (``designs/castle.yaml``, ``brickcraft/skills/weights/policy_small_dim.pt``) and work from any
working directory; weights may also be named by file name alone (``unet_seg_held.pt``).
"""

from __future__ import annotations

from pathlib import Path

PACKAGE_DIR = Path(__file__).resolve().parent
REPO_ROOT = PACKAGE_DIR.parent


def resolve_repo_path(path: str | Path) -> Path:
    """``path`` as given when it exists (or is absolute), else relative to the repository root when that exists.

    A path found in neither place is returned as given, so the caller's error names what the user wrote.
    """
    p = Path(path)
    if p.exists() or p.is_absolute():
        return p
    alt = REPO_ROOT / p
    return alt if alt.exists() else p


def weights_dir(package: str) -> Path:
    """The committed weights folder of a brickcraft package (``"perception"``, ``"skills"``)."""
    return PACKAGE_DIR / package / "weights"


def resolve_weights(path: str | Path, package: str) -> Path:
    """``path`` as :func:`resolve_repo_path` finds it, else the file of that name in ``package``'s weights folder.

    Raises:
        FileNotFoundError: when neither exists (the message names both places).
    """
    p = resolve_repo_path(path)
    if p.exists():
        return p
    cand = weights_dir(package) / Path(path).name
    if cand.exists():
        return cand
    raise FileNotFoundError(f"weights {str(path)!r} are neither a path nor a file in {weights_dir(package)}")


def portable_path(path: str | Path) -> str:
    """``path`` relative to the repository root when it lies inside it, else as given.

    Checkpoints and run records store this form, so they never record one machine's folders.
    """
    try:
        return Path(path).resolve().relative_to(REPO_ROOT).as_posix()
    except ValueError:
        return str(path)
