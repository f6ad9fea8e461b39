"""Command line: write a small inference-only copy of a policy checkpoint (see ``checkpoint.export_inference_checkpoint``)."""

from __future__ import annotations

from .checkpoint import export_inference_checkpoint


def main(argv: list[str] | None = None) -> int:
    """``python -m brickcraft.skills.diffusion.export SRC DST [--float32]``."""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m brickcraft.skills.diffusion.export",
                                 description="export a small inference-only policy checkpoint (EMA weights, "
                                             "float16 unless --float32, no optimiser state)")
    ap.add_argument("src")
    ap.add_argument("dst")
    ap.add_argument("--float32", action="store_true", help="keep float32 weights (actions identical to SRC)")
    a = ap.parse_args(argv)
    try:
        out = export_inference_checkpoint(a.src, a.dst, half=not a.float32)
    except (FileNotFoundError, ValueError) as exc:
        print(f"error: {exc}")
        return 2
    print(f"{out}: {out.stat().st_size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
