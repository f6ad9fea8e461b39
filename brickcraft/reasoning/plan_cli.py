"""``brickcraft plan DESIGN [--skills NAME] [--out DIR]``: plan a design, print the table, write the outputs.

Exit codes: 0 a plan was found; 1 no plan exists (the explanation is printed); 2 bad input (one line).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from brickcraft.bricks.io import DesignError, atomic_write_text, export_ldraw, load_design
from brickcraft.reasoning.config import CRITERIA, PlannerConfig
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.reasoning.planner import PlanningError, plan_assembly


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, no usage dump
        raise _BadInput(message)


class _BadInput(Exception):
    pass


def plan_table(plan: AssemblyPlan) -> str:
    """The plan as a fixed-width text table."""
    head = f"{'step':>4}  {'target':<8} {'shape':<5} {'color':<11} {'reference':<9} {'pos':<12} task encoding"
    lines = [head, "-" * len(head)]
    for s in plan.steps:
        ref = s.ref.id if s.ref is not None else "(hand)"
        enc = str(s.tau.paper()) if s.tau is not None else "-"
        pos = "({},{},{})".format(*s.tgt.pos)
        lines.append(f"{s.step_id:>4}  {s.tgt.id:<8} {s.tgt.type.shape:<5} {s.tgt.color:<11} {ref:<9} {pos:<12} {enc}")
    return "\n".join(lines)


def write_outputs(plan: AssemblyPlan, out: Path, config: PlannerConfig, pictures: bool = True) -> list[Path]:
    """Write plan.json, manual.ldr, steps/step_NN.png and stability.png under ``out``."""
    from brickcraft.reasoning.stability import analyze_stability

    out.mkdir(parents=True, exist_ok=True)
    files = [out / "plan.json", out / "manual.ldr"]
    atomic_write_text(files[0], plan.dumps() + "\n")
    export_ldraw(plan, files[1])
    if pictures:
        from brickcraft.reasoning.draw import save_stability_picture, save_step_picture

        for i in range(len(plan.steps)):
            files.append(save_step_picture(plan, i, out / "steps" / f"step_{i:02d}.png"))
        res = analyze_stability(plan.structure, config.contact_models())
        files.append(save_stability_picture(plan.structure, res.stress, out / "stability.png",
                                            f"{plan.structure.name}: max utilization {res.max_utilization:.3f} "
                                            f"({'stable' if res.stable else 'collapses'})"))
    return files


def main(argv: list[str] | None = None) -> int:
    """Run the ``plan`` command; returns the exit code."""
    p = _Parser(prog="brickcraft plan", description="Plan the assembly of a brick design.")
    p.add_argument("design", help="design file (.yaml/.yml, .ldr/.mpd, .txt BrickGPT, .json StableLego)")
    p.add_argument("--skills", default="paper", help="skill set: paper (default) or general")
    p.add_argument("--out", default=None, help="folder for plan.json, manual.ldr and pictures")
    p.add_argument("--disable", action="append", default=[], choices=list(CRITERIA),
                   help="switch a removal criterion off (repeatable)")
    p.add_argument("--no-pictures", action="store_true", help="skip the step and stability pictures")
    try:
        args = p.parse_args(sys.argv[1:] if argv is None else argv)
        if args.skills not in ("paper", "general"):
            raise _BadInput(f"unknown skill set {args.skills!r}; known: paper, general")
        config = PlannerConfig(skills=args.skills, **{c: False for c in args.disable})
        structure = load_design(args.design)
    except (_BadInput, DesignError) as exc:
        print(f"brickcraft plan: error: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    try:
        plan = plan_assembly(structure, config)
    except PlanningError as exc:
        print(f"no plan: {exc}")
        return 1
    dt = time.perf_counter() - t0
    print(f"{structure.name}: {len(structure)} bricks, skill set {config.skills}, planned in {dt * 1000:.0f} ms")
    print(plan_table(plan))
    if args.out:
        try:
            files = write_outputs(plan, Path(args.out), config, pictures=not args.no_pictures)
        except OSError as exc:
            print(f"brickcraft plan: error: cannot write outputs: {exc}", file=sys.stderr)
            return 2
        print(f"wrote {len(files)} files under {args.out} (plan.json, manual.ldr"
              f"{', steps/*.png, stability.png' if not args.no_pictures else ''})")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
