"""The ``brickcraft`` command line: run, validate, stages, plan.

Exit codes: 0 success; 1 a run failed (a stage raised); 2 bad input (a missing recipe or input file, a file
that is not UTF-8 or not safe YAML -- duplicate keys, anchors/aliases --, an unknown key or override, a refused
``_target_`` or Hydra code setting, validation errors). ``--debug`` shows tracebacks instead of one clear line.
"""

from __future__ import annotations

import argparse
import dataclasses
import logging
import sys
from pathlib import Path
from typing import Sequence

EPILOG = "Exit codes: 0 ok, 1 run failed, 2 bad input. Add --debug for tracebacks."


class _NoItemDetail(logging.Filter):
    """Keep per-map-item lines (cache hits of item 17, ...) in run.log only."""

    def filter(self, record: logging.LogRecord) -> bool:
        return "[item " not in record.getMessage()


def _console_logging() -> logging.Handler:
    h = logging.StreamHandler(sys.stderr)
    h.setFormatter(logging.Formatter("[%(name)s] %(message)s"))
    h.addFilter(_NoItemDetail())
    h.setLevel(logging.INFO)
    logger = logging.getLogger("brickcraft")
    logger.addHandler(h)
    logger.setLevel(logging.INFO)
    return h


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="brickcraft", description="BrickCraft: recipes of typed stages for "
                                "long-horizon brick assembly.", epilog=EPILOG)
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")
    r = sub.add_parser("run", help="compose, validate and run a recipe", epilog=EPILOG,
                       description="Run RECIPE with Hydra overrides (group=option, key=value, +new.key=value, "
                       "hydra.run.dir=DIR). With -m, comma lists sweep (a=1,2 b=x,y runs 4 jobs).")
    r.add_argument("recipe", help="the recipe YAML (e.g. recipes/hello.yaml)")
    r.add_argument("overrides", nargs="*", help="Hydra overrides")
    r.add_argument("-m", "--multirun", action="store_true", help="sweep over comma-separated override values")
    r.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors")
    v = sub.add_parser("validate", help="check a recipe without running it", epilog=EPILOG,
                       description="Compose RECIPE with overrides and report every validation error at once.")
    v.add_argument("recipe")
    v.add_argument("overrides", nargs="*")
    v.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors")
    s = sub.add_parser("stages", help="list registered stages, their ports, config and options", epilog=EPILOG)
    s.add_argument("--stages-dir", default="stages", help="config group folder to list options from "
                   "(default: ./stages)")
    s.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks on errors")
    sub.add_parser("plan", help="plan an assembly (brickcraft plan --help)", add_help=False)
    sub.add_parser("generate", help="write benchmark-tier designs (brickcraft generate --help)", add_help=False)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``brickcraft`` command."""
    argv = list(sys.argv[1:] if argv is None else argv)
    pre = argv[: argv.index("plan")] if "plan" in argv else argv
    if "plan" in argv and all(a.startswith("-") for a in pre):
        return _plan(argv[argv.index("plan") + 1:], "--debug" in pre)
    gpre = argv[: argv.index("generate")] if "generate" in argv else argv
    if "generate" in argv and all(a.startswith("-") for a in gpre):  # the tier generator's own argument parser
        from brickcraft.reasoning.tiers import main as generate_main

        return int(generate_main(argv[argv.index("generate") + 1:]) or 0)
    parser = _parser()
    if not argv:
        parser.print_help()
        return 2
    args, extra = parser.parse_known_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    bad = [a for a in extra if a.startswith("-")]
    if bad or (extra and args.command not in ("run", "validate")):
        parser.error(f"unrecognized arguments: {' '.join(bad or extra)}")
    if extra:
        args.overrides = list(args.overrides) + extra
    debug = bool(getattr(args, "debug", False))
    from brickcraft.engine.errors import RecipeInvalid, RecipeLoadError, StageFailed

    try:
        if args.command == "run":
            return _run(args)
        if args.command == "validate":
            return _validate(args)
        if args.command == "stages":
            return _stages(Path(args.stages_dir))
        return 2
    except (RecipeInvalid, RecipeLoadError) as exc:
        if debug:
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except StageFailed as exc:
        if debug:
            if exc.details:
                print(exc.details, file=sys.stderr)
            raise
        print(f"error: {exc}", file=sys.stderr)
        return 2 if exc.bad_input else 1  # 2: the stage blamed the input (a bad file or setting)
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # unexpected: still one line unless --debug
        if debug:
            raise
        print(f"error: {type(exc).__name__}: {exc} (run with --debug for the traceback)", file=sys.stderr)
        return 1


def _run(args: argparse.Namespace) -> int:
    from brickcraft.engine.recipe import run_recipe

    handler = _console_logging()
    try:
        results = run_recipe(args.recipe, args.overrides, multirun=args.multirun)
    finally:
        logging.getLogger("brickcraft").removeHandler(handler)
    for r in results:
        print(summary(r))
    return 0


def summary(result) -> str:
    """A short text summary of a run: nodes with wall times and cache status, metrics, the run folder."""
    lines = [f"run folder: {result.run_dir}", f"{'node':<32} {'wall_s':>9} {'calls':>6}  cache"]
    for k, t in result.timings.items():
        lines.append(f"{k:<32} {t['wall_s']:>9.3f} {t['calls']:>6}  {t['cache']}")
    lines.append(f"total {result.wall_s:.3f} s; cache hits {result.cache_hits}, misses {result.cache_misses}")
    metrics = {k: v for k, v in result.metrics.items() if not k.startswith("cache/")}
    if metrics:
        lines.append("metrics: " + ", ".join(f"{k}={_fmt(v)}" for k, v in metrics.items()))
    return "\n".join(lines)


def _fmt(v: object) -> str:
    return f"{v:.4g}" if isinstance(v, float) else str(v)


def _validate(args: argparse.Namespace) -> int:
    from brickcraft.engine.recipe import load_recipe

    r = load_recipe(args.recipe, args.overrides)
    print(f"{args.recipe}: ok ({len(r.pipeline.nodes)} nodes)")
    return 0


def _stages(stages_dir: Path) -> int:
    from brickcraft.engine.ports import type_name
    from brickcraft.engine import registry
    from brickcraft.safeload import SafeLoadError, load_yaml_file

    options: dict[str, list[str]] = {}
    if stages_dir.is_dir():
        for f in sorted(stages_dir.glob("*/*.yaml")):
            try:
                data = load_yaml_file(f)  # the same safe loader as recipes: no aliases, no duplicate keys
                st = data.get("_stage_", "?") if isinstance(data, dict) else "?"
            except SafeLoadError:
                st = "?"
            options.setdefault(str(st), []).append(f"{f.parent.name}={f.stem}")
    reg = registry()
    for name in sorted(reg):
        cls = reg[name]
        print(f"{name}  (v{cls.version}, {cls.__module__}.{cls.__qualname__})")
        doc = (cls.__doc__ or "").strip().splitlines()
        if doc:
            print(f"    {doc[0]}")
        ins = ", ".join(f"{p}: {type_name(t)}{' (optional)' if p in cls.optional_inputs else ''}"
                        for p, t in cls.inputs.items())
        print(f"    in:     {ins or '-'}")
        print(f"    out:    {', '.join(f'{p}: {type_name(t)}' for p, t in cls.outputs.items()) or '-'}")
        fields = []
        for f in dataclasses.fields(cls.Config):
            if f.default is not dataclasses.MISSING:
                d = repr(f.default)
            elif f.default_factory is not dataclasses.MISSING:
                d = repr(f.default_factory())
            else:
                d = "(required)"
            fields.append(f"{f.name}={d}")
        print(f"    config: {', '.join(fields) or '-'}")
        if not cls.cacheable:
            print("    cacheable: no")
        if name in options:
            print(f"    options: {', '.join(options.pop(name))}")
    for st, opts in sorted(options.items()):
        print(f"(options naming unregistered stage {st!r}: {', '.join(opts)})")
    return 0


def _plan(argv: list[str], debug: bool) -> int:
    try:
        from brickcraft.reasoning.plan_cli import main as plan_main
    except ModuleNotFoundError as exc:
        if debug:
            raise
        if exc.name and exc.name.startswith("brickcraft.reasoning"):
            print("error: 'brickcraft plan' needs brickcraft.reasoning.plan_cli, which is not installed in this "
                  "tree yet", file=sys.stderr)
            return 2
        raise
    return int(plan_main(argv) or 0)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
