"""Study verbs: ``pipeline`` (the main job, or its --check plan) and ``tradeoff`` (the speed-accuracy study)."""
from __future__ import annotations

from pathlib import Path

from ..pipeline import check_out, format_plan, plan_pipeline, run_pipeline
from ..progress import on_terminal
from ..scene import load_scene, shipped_scenes
from ..tradeoff import QUICK, run_tradeoff
from .options import Verb


def add_pipeline(sp) -> None:
    """The options of ``pipeline``."""
    sp.add_argument("--scene", default=None,
                    help=f"TOML scene, or the name of a shipped one ({', '.join(shipped_scenes())}); None: default")
    sp.add_argument("--out", default="results/pipeline", help="output folder")
    sp.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")
    sp.add_argument("--check", action="store_true",
                    help="validate the whole scene and print the plan (stages, runs, estimated cost); run nothing")


def do_pipeline(args) -> dict:
    """The pipeline on a scene, or its plan with --check."""
    scene = load_scene(args.scene)
    if args.check:
        check_out(scene, args.out)  # a folder of another scene would be refused by the run: so by the check
        plan = plan_pipeline(scene, args.workers)
        if not args.json:
            print(format_plan(plan))
        return plan | {"failed": 0}
    bars = on_terminal(not args.json)  # bars on a terminal; piped or logged, one line per stage instead
    summary = run_pipeline(scene, args.out, workers=args.workers, progress=bars, stage_lines=not bars)
    if not args.json:
        print((Path(args.out) / "report.md").read_text())
    return summary


def add_tradeoff(sp) -> None:
    """The options of ``tradeoff``."""
    sp.add_argument("--quick", action="store_true", help="a small plan (about a minute) instead of the full one")
    sp.add_argument("--out", default="results/tradeoff", help="output folder")
    sp.add_argument("--workers", type=int, default=None, help="worker processes (None: one per core)")


def do_tradeoff(args) -> dict:
    """The speed-accuracy study; its tables."""
    res = run_tradeoff(args.out, QUICK if args.quick else None, workers=args.workers,
                       progress=on_terminal(not args.json),
                       command="multiscale tradeoff" + (" --quick" if args.quick else ""))
    if not args.json:
        print(Path(res["files"]["table"]).read_text())
    return {"out": str(args.out), "files": res["files"], "wall_seconds": res["wall_seconds"],
            "machine": res["machine"], "tables": res["tables"], "units": res.get("units")}


#: The verbs of this group: options, handler, whether a result reports a failure (exit 1).
COMMANDS = {
    "pipeline": Verb(add_pipeline, do_pipeline, lambda r: bool(r.get("failed"))),
    "tradeoff": Verb(add_tradeoff, do_tradeoff),
}

__all__ = ["COMMANDS"]
