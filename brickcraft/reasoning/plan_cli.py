"""``brickcraft plan DESIGN [--skills NAME] [--out DIR]``: plan a design, print the table, write the outputs.

Exit codes: 0 a plan was found; 1 no plan exists (the explanation is printed); 2 bad input (one line).

``--out DIR`` is whole or untouched. The outputs are written into a hidden folder beside DIR
(``.DIR.plan-tmp-<pid>-<hex>``) and swapped in once complete, so DIR never mixes files of two plans (no step
pictures left from an earlier, longer plan) and an error leaves DIR as it was (or absent). DIR may be new, empty,
or an earlier output of this command (only ``plan.json``, ``manual.ldr``, ``stability.png`` and
``steps/step_NN.png`` in it); a folder holding anything else is refused with exit 2 and left alone, since the
swap replaces the whole folder. Leftovers of a killed run (the hidden folders, named with their process) are
removed by the next run into the same DIR.

Heavy modules load only when needed: OpenCV for the pictures, scipy on the first LP (see ``lp_solve``).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import secrets
import shutil
import stat
import sys
import time
from pathlib import Path

from brickcraft.atomic import FILE_MODE, atomic_write_text, pid_alive
from brickcraft.bricks.io import DesignError, export_ldraw, load_design
from brickcraft.reasoning.config import CRITERIA, PlannerConfig
from brickcraft.reasoning.plan import AssemblyPlan
from brickcraft.reasoning.planner import PlanningError, plan_assembly

# What ``write_outputs`` puts in a folder; anything else in --out DIR is the user's and makes us refuse.
OWNED_FILES = ("plan.json", "manual.ldr", "stability.png")
STEPS_DIR = "steps"
_STEP_FILE = re.compile(r"^step_\d{2,}\.png$")
_STAGING = re.compile(r"^\.(?P<name>.+)\.plan-(?:tmp|old)-(?P<pid>\d+)-[0-9a-f]{8}$")


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, exit 2, no usage dump
        raise _BadInput(message)


class _BadInput(Exception):
    pass


class OutputFolderError(ValueError):
    """``--out DIR`` cannot take the outputs (a file, or a folder with files this command did not write)."""


def plan_table(plan: AssemblyPlan) -> str:
    """The plan as a fixed-width text table."""
    head = (f"{'step':>4}  {'target':<8} {'shape':<5} {'color':<11} {'reference':<9} {'pos':<12} {'grasp':<5} "
            f"task encoding")
    lines = [head, "-" * len(head)]
    for s in plan.steps:
        ref = s.ref.id if s.ref is not None else "(hand)"
        enc = str(s.tau.paper()) if s.tau is not None else "-"
        pos = "({},{},{})".format(*s.tgt.pos)
        grasp = s.grasp_axis or "-"
        lines.append(f"{s.step_id:>4}  {s.tgt.id:<8} {s.tgt.type.shape:<5} {s.tgt.color:<11} {ref:<9} {pos:<12} "
                     f"{grasp:<5} {enc}")
    return "\n".join(lines)


def write_outputs(plan: AssemblyPlan, out: Path, config: PlannerConfig, pictures: bool = True) -> list[Path]:
    """Write plan.json, manual.ldr, steps/step_NN.png and stability.png under ``out`` (file by file; see
    :func:`publish_outputs` for the whole-folder swap of ``brickcraft plan --out``)."""
    out.mkdir(parents=True, exist_ok=True)
    files = [out / "plan.json", out / "manual.ldr"]
    atomic_write_text(files[0], plan.dumps() + "\n")
    export_ldraw(plan, files[1])
    os.chmod(files[1], FILE_MODE)  # export_ldraw's writer may keep mkstemp's 0600
    if pictures:
        from brickcraft.reasoning.draw import save_stability_picture, save_step_picture
        from brickcraft.reasoning.stability import analyze_stability

        for i in range(len(plan.steps)):
            files.append(save_step_picture(plan, i, out / STEPS_DIR / f"step_{i:02d}.png"))
        res = analyze_stability(plan.structure, config.contact_models())
        files.append(save_stability_picture(plan.structure, res.stress, out / "stability.png",
                                            f"{plan.structure.name}: max utilization {res.max_utilization:.3f} "
                                            f"({'stable' if res.stable else 'collapses'})"))
    return files


def _debris(name: str) -> bool:
    """A hidden temporary of one of our files left by a killed writer (``.plan.json.tmp-…``)."""
    return any(name.startswith(f".{f}.") for f in OWNED_FILES) or name.startswith(".step_")


def foreign_entries(out: Path) -> list[str]:
    """Entries of the folder ``out`` that :func:`write_outputs` does not write (relative names, sorted)."""
    bad = []
    for p in sorted(out.iterdir()):
        if p.is_symlink():
            bad.append(p.name)
        elif p.name in OWNED_FILES and p.is_file() or _debris(p.name):
            continue
        elif p.name == STEPS_DIR and p.is_dir():
            bad += [f"{STEPS_DIR}/{q.name}" for q in sorted(p.iterdir())
                    if q.is_symlink() or not (q.is_file() and (_STEP_FILE.match(q.name) or _debris(q.name)))]
        else:
            bad.append(p.name)
    return bad


def check_out_folder(out: Path) -> None:
    """Raise :class:`OutputFolderError` unless ``out`` is absent, empty, or an earlier plan output."""
    if not out.exists():
        return
    if not out.is_dir():
        raise OutputFolderError(f"--out {out}: exists and is not a folder")
    try:
        foreign = foreign_entries(out)
    except OSError as exc:
        raise OutputFolderError(f"--out {out}: cannot list it ({exc.strerror or exc})") from None
    if foreign:
        shown = ", ".join(foreign[:3]) + (f" and {len(foreign) - 3} more" if len(foreign) > 3 else "")
        raise OutputFolderError(f"--out {out}: holds files brickcraft plan did not write ({shown}); it replaces "
                                f"the whole folder, so give a new or empty folder or an earlier plan output")


def _sweep_staging(out: Path) -> None:
    """Remove staging / old folders of ``out`` left by plan runs that no longer exist (killed mid-write)."""
    with contextlib.suppress(OSError):
        for p in out.parent.iterdir():
            m = _STAGING.match(p.name)
            if m and m["name"] == out.name and int(m["pid"]) != os.getpid() and not pid_alive(int(m["pid"])):
                shutil.rmtree(p, ignore_errors=True)


def _sibling(out: Path, kind: str) -> Path:
    return out.with_name(f".{out.name}.plan-{kind}-{os.getpid()}-{secrets.token_hex(4)}")


def _swap_in(staging: Path, out: Path) -> None:
    """Put the complete ``staging`` folder at ``out``, moving an earlier ``out`` aside and deleting it after."""
    if not out.exists():
        os.rename(staging, out)
        return
    with contextlib.suppress(OSError):  # keep the folder's own mode (the user's choice), not the default
        os.chmod(staging, stat.S_IMODE(out.stat().st_mode))
    old = _sibling(out, "old")
    os.rename(out, old)
    try:
        os.rename(staging, out)
    except BaseException:
        os.rename(old, out)
        raise
    shutil.rmtree(old, ignore_errors=True)


def publish_outputs(plan: AssemblyPlan, out: Path, config: PlannerConfig, pictures: bool = True) -> list[Path]:
    """Write the outputs into a staging folder beside ``out`` and swap it in whole (see the module docstring).

    Raises:
        OutputFolderError: ``out`` holds files this command did not write (nothing is changed).
        OSError: the outputs could not be written (``out`` is left as it was, no staging folder remains).
    """
    out = Path(os.path.realpath(out))  # a symlink named as --out keeps pointing at the new folder
    check_out_folder(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    _sweep_staging(out)
    staging = _sibling(out, "tmp")
    os.mkdir(staging)  # 0o777 less the umask, as any new folder (mkdtemp would give 0700)
    try:
        files = write_outputs(plan, staging, config, pictures)
        _swap_in(staging, out)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    return [out / f.relative_to(staging) for f in files]


DESIGN_SUFFIXES = (".yaml", ".yml", ".ldr", ".mpd", ".txt", ".json")


def design_files(paths: list[str]) -> list[Path]:
    """The design files named: files as given, folders expanded to their design files (sorted, not recursive)."""
    out: list[Path] = []
    for raw in paths:
        p = Path(raw)
        if p.is_dir():
            found = sorted(f for f in p.iterdir() if f.is_file() and f.suffix.lower() in DESIGN_SUFFIXES)
            if not found:
                raise _BadInput(f"{p}: the folder holds no design files ({', '.join(DESIGN_SUFFIXES)})")
            out += found
        else:
            out.append(p)
    return out


#: the keys of a reasoning option file that ``--skills FILE`` takes (the stage's own keys are not the planner's)
SKILL_FILE_KEYS = ("skills", "taus", "reach", "prefer_taus")
_STAGE_ONLY_KEYS = ("_stage_", "write_files", "pictures", "grasp_axis", "grasp_choice", "camera_anchor")


def _skill_options(spec: str) -> dict:
    """PlannerConfig keys of ``--skills``: a named set, or the skill keys of a reasoning option YAML."""
    if spec in ("paper", "general", "reach"):
        return {"skills": spec}
    if not spec.endswith((".yaml", ".yml")):
        raise _BadInput(f"unknown skill set {spec!r}; known: paper, general, reach, or a reasoning option .yaml")
    import yaml

    try:
        m = yaml.safe_load(Path(spec).read_text())
    except OSError as exc:
        raise _BadInput(f"--skills {spec}: cannot read it ({exc.strerror})") from None
    except yaml.YAMLError as exc:
        raise _BadInput(f"--skills {spec}: not YAML ({str(exc).splitlines()[0]})") from None
    if not isinstance(m, dict) or "taus" not in m:
        raise _BadInput(f"--skills {spec}: a reasoning option with a 'taus' list is needed")
    bad = sorted(set(m) - set(SKILL_FILE_KEYS) - set(_STAGE_ONLY_KEYS))
    if bad:
        raise _BadInput(f"--skills {spec}: unknown keys {bad}; a skill file has {', '.join(SKILL_FILE_KEYS)}")
    out = {k: m[k] for k in SKILL_FILE_KEYS if k in m}
    out.setdefault("skills", "custom")
    return out


def main(argv: list[str] | None = None) -> int:
    """Run the ``plan`` command; returns the exit code."""
    p = _Parser(prog="brickcraft plan", description="Plan the assembly of brick designs: one file, several, or "
                "folders of them (one process: the start-up is paid once).",
                epilog="Exit codes: 0 every design planned, 1 some design has no plan, 2 bad input (a design file "
                       "that does not load, or an --out folder that holds files this command did not write).")
    p.add_argument("design", nargs="+", help="design files (.yaml/.yml incl. WorkBenchMark tasks, .ldr/.mpd, .txt "
                   "BrickGPT, .json StableLego) or folders of them")
    p.add_argument("--skills", default="paper", help="skill set: paper (default), general, reach (general plus "
                   "references a few studs away), or a reasoning option file with its taus (e.g. "
                   "stages/reasoning/t_general.yaml)")
    p.add_argument("--out", default=None, help="folder for plan.json, manual.ldr and pictures (several designs: one "
                   "sub-folder per design): new, empty or an earlier plan output; replaced as a whole once every "
                   "file is written")
    p.add_argument("--disable", action="append", default=[], choices=list(CRITERIA),
                   help="switch a removal criterion off (repeatable)")
    p.add_argument("--grasp", default="any", choices=["any", "fixed"],
                   help="any: try every grasp the gripper can make (default); fixed: fingers always close along y")
    p.add_argument("--no-pictures", action="store_true", help="skip the step and stability pictures")
    p.add_argument("--quiet", action="store_true", help="several designs: one line per design, no plan tables")
    try:
        args = p.parse_args(sys.argv[1:] if argv is None else argv)
        config = PlannerConfig(**_skill_options(args.skills), grasp_choice=args.grasp,
                               **{c: False for c in args.disable})
        files = design_files(args.design)
        batch = len(files) > 1
        outs = [Path(args.out) / f.stem if batch else Path(args.out) for f in files] if args.out else []
        if batch and len({o.name for o in outs}) != len(outs):
            raise _BadInput("two designs share a file name; --out needs one sub-folder per design")
        for o in outs:  # before planning, so a refused folder costs nothing and prints no table
            check_out_folder(Path(os.path.realpath(o)))
        structures = [load_design(f) for f in files]  # a bad one stops the batch before any planning, named
    except (_BadInput, DesignError, OutputFolderError) as exc:
        print(f"brickcraft plan: error: {exc}".splitlines()[0], file=sys.stderr)
        return 2
    planned, times = 0, []
    for k, structure in enumerate(structures):
        t0 = time.perf_counter()
        try:
            plan = plan_assembly(structure, config)
        except PlanningError as exc:
            times.append(time.perf_counter() - t0)
            lines = str(exc).splitlines()
            first = lines[1].strip() if len(lines) > 1 else str(exc)
            print(f"no plan: {exc}" if not (batch and args.quiet) else f"{structure.name}: no plan: {first}")
            continue
        dt = time.perf_counter() - t0
        times.append(dt)
        planned += 1
        print(f"{structure.name}: {len(structure)} bricks, skill set {config.skills}, planned in {dt * 1000:.0f} ms")
        if not (batch and args.quiet):
            print(plan_table(plan))
        if args.out:
            try:
                written = publish_outputs(plan, outs[k], config, pictures=not args.no_pictures)
            except OutputFolderError as exc:  # changed since the check above (another process wrote there)
                print(f"brickcraft plan: error: {exc}", file=sys.stderr)
                return 2
            except OSError as exc:
                print(f"brickcraft plan: error: cannot write outputs under {outs[k]}: {exc}", file=sys.stderr)
                return 2
            if not batch:
                print(f"wrote {len(written)} files under {args.out} (plan.json, manual.ldr"
                      f"{', steps/*.png, stability.png' if not args.no_pictures else ''})")
    if batch:
        import statistics

        print(f"planned {planned}/{len(structures)} designs; planning time median "
              f"{statistics.median(times) * 1000:.1f} ms, max {max(times) * 1000:.1f} ms"
              + (f"; outputs under {args.out}/<design>/" if args.out else ""))
    return 0 if planned == len(structures) else 1


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
