"""Atomistic stage: Lennard-Jones fcc nanoparticles colliding head-on, integrated by LAMMPS through ASE (LJ units,
which are ASE's own units here: epsilon = 1 eV, sigma = 1 Angstrom, m = 1 amu, tau = ASE's time unit).

The names below are imported on first use (PEP 562): an MPI rank that runs one collision imports the collision
and its engine, not the sweep, its plots or MDAnalysis (issue 29: ~0.5 s of each rank's start-up)."""
from importlib import import_module

#: Public name -> the submodule that defines it.
_LAZY = {"colliding_pair": "build", "lj_sphere": "build", "fcc_lattice_constant": "lattice",
         "CollisionResult": "result", "NVESettings": "protocol", "collide": "collision",
         "run_collision": "collision", "thermalize": "thermalization", "lj_calculator": "potential",
         "particle_labels": "potential", "run_sweep": "sweep", "to_universe": "trajectory"}


def __getattr__(name: str):
    """The public ``name`` from its submodule, imported now (AttributeError for any other name)."""
    if name not in _LAZY:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(import_module(f".{_LAZY[name]}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    """The module's names, the lazy ones included."""
    return sorted(set(globals()) | set(_LAZY))


__all__ = ["colliding_pair", "lj_sphere", "fcc_lattice_constant", "CollisionResult", "NVESettings", "collide",
           "run_collision", "thermalize", "lj_calculator", "particle_labels", "run_sweep", "to_universe"]
