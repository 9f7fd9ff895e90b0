"""The project's own LAMMPS styles, compiled from ``src/`` against the installed ``lammps`` wheel and loaded with
``plugin load`` (issue 24: a per-contact DEM law). Empty until its first style lands."""

__all__ = []
