"""Command line: ``multiscale <verb>``; ``--json`` prints the result as one JSON object on stdout.

A table of verbs (:data:`VERBS`: verb -> its group module and one line of help), each group one module of this
package with a ``COMMANDS`` table (:class:`~multiscale.cli.options.Verb`: options, handler, failure test),
imported by name only when one of its verbs runs (as ``ase/cli/main.py`` does). Atomistic verbs take and print LJ
reduced units (sigma, sigma/tau, tau, epsilon/kB, epsilon), mesoscale verbs DEM reduced units.
"""
from __future__ import annotations

import argparse
import copy
import importlib
import re
import sys

from .. import __version__
from ..errors import MultiscaleError, ParameterError
from ..io import to_json
from ..progress import progress_lines
from ..provenance import HandoffError

#: Every verb: (its group module in this package, one line of help), in the order ``--help`` lists them.
VERBS = {
    "info": ("atomistic", "versions of the package and engines, LAMMPS packages, unit mapping"),
    "collide": ("atomistic", "one head-on collision of two LJ nanoparticles"),
    "adhesion": ("atomistic", "work of adhesion, pull-off force and Tabor parameter of LJ particles (real runs)"),
    "moments": ("atomistic", "critical rolling and twisting moments of an adhesive LJ pair held in contact"),
    "sweep": ("atomistic", "e(v) over speeds x thermal seeds in parallel; table, plot, per-run files"),
    "validate-contact": ("contact", "two-body LAMMPS GRANULAR runs against Hertz/JKR/DMT theory (SI in)"),
    "aggregate": ("contact", "a fractal aggregate of identical spheres (d = 1), written as extxyz"),
    "fragments": ("contact", "connected fragments of a sphere configuration (extxyz with radii)"),
    "fit-dissipation": ("bridge", "fit a sweep's e(v), calibrate DEM damping, write a hand-off file"),
    "restitution": ("bridge", "e(v) of the handed-off DEM contact from real two-sphere (or sphere-wall) impacts"),
    "provenance": ("bridge", "lineage of a hand-off file down to the raw runs, or a check of a record store"),
    "impact": ("mesoscale", "throw an aggregate at a flat wall (LAMMPS GRANULAR) until it settles"),
    "campaign": ("mesoscale", "random aggregates x impact speeds at the wall; statistics and a report"),
    "pipeline": ("studies", "the main job: sweep -> fit -> calibration -> hand-off -> campaign -> report"),
    "tradeoff": ("studies", "the speed-accuracy study: cost against error of each knob, table + plot"),
}


class _DefaultsHelp(argparse.ArgumentDefaultsHelpFormatter):
    """argparse's formatter that appends each option's default, except to a required option (it has none); a
    list default reads as the comma-separated text the option takes (``0.1,0.5``, not ``[0.1, 0.5]``)."""

    def _get_help_string(self, action):
        return action.help if action.required else super()._get_help_string(action)

    def _expand_help(self, action):
        if isinstance(action.default, (list, tuple)):
            action = copy.copy(action)
            action.default = ",".join(f"{v:g}" if isinstance(v, float) else str(v) for v in action.default)
        return super()._expand_help(action)


def verb(name: str):
    """The :class:`~multiscale.cli.options.Verb` of ``name``, its group module imported now."""
    return importlib.import_module(f"{__name__}.{VERBS[name][0]}").COMMANDS[name]


def build_parser(verbs=None) -> argparse.ArgumentParser:
    """The ``multiscale`` argument parser: a sub-command per verb, the options of ``verbs`` (default: all; a verb
    left out has its help line only, and its group module is not imported)."""
    p = argparse.ArgumentParser(prog="multiscale", description=__doc__.split("\n\n")[0])
    p.add_argument("--version", action="version", version=f"multiscale {__version__} ('multiscale info': engines)")
    sub = p.add_subparsers(dest="verb", required=True)
    for name, (_, help_text) in VERBS.items():
        sp = sub.add_parser(name, help=help_text, description=help_text, formatter_class=_DefaultsHelp)
        sp.add_argument("--json", action="store_true", help="print the result as one JSON object on stdout")
        if verbs is None or name in verbs:
            verb(name).add(sp)
    return p


#: A negative number as an option's value, alone or first of a comma-separated list (argparse takes ``-70e9`` and
#: ``-1,0.5`` for options, not for numbers).
_NUMBER = r"(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
_NEGATIVE_NUMBER = re.compile(rf"^-{_NUMBER}(,\s*[-+]?{_NUMBER})*,?$")


def _joined_negatives(argv: list[str]) -> list[str]:
    """``--flag -70e9`` as ``--flag=-70e9`` (also ``--flag -1,0.5``), so that negative numbers in any notation
    parse (and are then checked, naming the flag)."""
    out: list[str] = []
    for word in argv:
        if _NEGATIVE_NUMBER.match(word) and out and out[-1].startswith("--") and "=" not in out[-1]:
            out[-1] = f"{out[-1]}={word}"
        else:
            out.append(word)
    return out


#: Internal parameter names that reach the user under another flag (the first one the verb has is used).
_FLAG_OF = {"max_speed": ("--velocity", "--velocities", "--max-impact-speed"), "log_file": ("--out",),
            "trajectory": ("--out",), "velocities": ("--velocities",), "equilibrium_separation": ("--z0",)}


def _user_words(err: ParameterError, parser: argparse.ArgumentParser, verb: str) -> str:
    """The error in the user's words: a parameter that is an option of ``verb`` is named by its flag."""
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction)).choices[verb]  # noqa: SLF001
    flags = {o for a in sub._actions for o in a.option_strings}  # noqa: SLF001 - argparse keeps no public list
    candidates = (*_FLAG_OF.get(err.name, ()), "--" + err.name.replace("_", "-"))
    flag = next((f for f in candidates if f in flags), None)
    if flag is None or err.name.startswith("-"):
        return str(err)
    return str(err).replace(f"{err.name}=", f"{flag}=", 1).replace(f": {err.name} must", f": {flag} must", 1)


def main(argv: list[str] | None = None) -> int:
    """Run ``multiscale <verb>``; exit code 0 (done), 1 (a run or check failed), 2 (bad input, nothing run)."""
    argv = _joined_negatives(sys.argv[1:] if argv is None else list(argv))
    name = next((w for w in argv if not w.startswith("-")), None)
    parser = build_parser([name])  # only the verb asked for is imported
    args = parser.parse_args(argv)
    command = verb(args.verb)
    progress_lines(not args.json and not (sys.stdout.isatty() and sys.stderr.isatty()))  # piped: lines, no bars
    try:
        result = command.run(args)
    except ParameterError as err:
        print(f"multiscale {args.verb}: error: {_user_words(err, parser, args.verb)}", file=sys.stderr)
        return 2
    except HandoffError as err:  # a hand-off file given by the user that does not hold up
        print(f"multiscale {args.verb}: error: --params / HANDOFF: {err}", file=sys.stderr)
        return 2
    except MultiscaleError as err:
        print(f"multiscale {args.verb}: failed: {err}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:  # Ctrl-C: what finished is kept (records, run files); the same command resumes
        print(f"\nmultiscale {args.verb}: interrupted; rerun the same command to resume (finished runs are kept)",
              file=sys.stderr)
        return 130
    except OSError as err:  # the disk, not the input: a late write failed (full disk, a folder made read-only)
        print(f"multiscale {args.verb}: failed: could not write {err.filename or ''}: {err.strerror or err}",
              file=sys.stderr)
        return 1
    finally:
        progress_lines(False)  # a caller's later library calls in this process print no lines
    if args.json:
        print(to_json(result, indent=None))
    elif args.verb == "info":
        print(to_json(result))
    return 1 if command.failed(result) else 0


__all__ = ["VERBS", "verb", "build_parser", "main"]


if __name__ == "__main__":
    sys.exit(main())
