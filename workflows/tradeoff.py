"""The speed-accuracy study (issue 7): cost against error for every knob, written as a table, a plot and the raw runs.

    python workflows/tradeoff.py [--out data/tradeoff] [--workers 2] [--quick]
    python workflows/tradeoff.py --from-json data/tradeoff/tradeoff.json   # rewrite table and plot only

The committed ``data/tradeoff/tradeoff.md`` is this script's output on the machine it names. What is varied and how
errors are measured: ``multiscale.tradeoff`` (module docstring). Same as ``multiscale tradeoff``.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

from multiscale.tradeoff import QUICK, run_tradeoff, write_tables


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default="data/tradeoff")
    ap.add_argument("--workers", type=int, default=None)
    ap.add_argument("--quick", action="store_true", help="the small plan (about a minute)")
    ap.add_argument("--from-json", help="an earlier tradeoff.json: rewrite its table and plot next to it")
    args = ap.parse_args()
    if args.from_json:
        path = Path(args.from_json)
        files = write_tables(json.loads(path.read_text()), path.parent)
    else:
        command = "python workflows/tradeoff.py" + (" --quick" if args.quick else "")
        files = run_tradeoff(args.out, QUICK if args.quick else None, workers=args.workers, command=command)["files"]
    print(Path(files["table"]).read_text())


if __name__ == "__main__":
    main()
