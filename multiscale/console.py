"""The ``multiscale`` console command. Kept apart from :mod:`multiscale.cli` so that the worker processes, which
re-import the command's script when they start (``spawn``), do not import every verb: that costs ~1 s a process."""
from __future__ import annotations


def main(argv: list[str] | None = None) -> int:
    """Run ``multiscale <verb>`` (:func:`multiscale.cli.main`); returns the exit code."""
    from multiscale.cli import main as cli_main  # here, not at the top: see the module docstring
    return cli_main(argv)


__all__ = ["main"]
