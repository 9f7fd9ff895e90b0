"""What every verb group shares: the :class:`Verb` its ``COMMANDS`` table holds and comma-separated numbers. No stage
is imported here: a verb's group module is imported only when that verb runs."""
from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path
from typing import NamedTuple

from ..errors import ParameterError



class Verb(NamedTuple):
    """One ``multiscale`` verb: ``add(parser)`` adds its options, ``run(args)`` returns its JSON-ready result,
    ``failed(result)`` says whether that result reports a failed run or check (exit 1)."""
    add: Callable
    run: Callable
    failed: Callable = lambda result: False  # noqa: E731


def floats(text: str) -> list[float]:
    """A comma-separated list of numbers (an argparse ``type``), in the option's units."""
    try:
        return [float(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a comma-separated list of numbers") from None


def words(text: str) -> list[str]:
    """A comma-separated list of words (an argparse ``type``): names or folders, empty items dropped."""
    return [x for x in text.split(",") if x]


def fresh_folder(flag: str, path: str | Path) -> Path:
    """The ``--out`` folder of a verb that does not resume: refused before anything runs if it exists with
    anything in it (the new files would sit beside an earlier run's, e.g. its figure or trajectory)."""
    path = Path(path)
    if path.exists() and (not path.is_dir() or any(path.iterdir())):
        raise ParameterError(flag, str(path), "a new or empty folder (this verb does not resume: the files of an "
                                              "earlier run would stay beside the new ones); choose another or "
                                              "remove it")
    return path


__all__ = ["Verb", "floats", "words", "fresh_folder"]
