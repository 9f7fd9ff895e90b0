"""Atomistic stage: Lennard-Jones fcc nanoparticles colliding head-on, integrated by LAMMPS through ASE (LJ units,
which are ASE's own units here: epsilon = 1 eV, sigma = 1 Angstrom, m = 1 amu, tau = ASE's time unit)."""
from .build import colliding_pair, lj_sphere
from .collision import collide, run_collision
from .protocol import NVESettings
from .result import CollisionResult
from .thermalization import thermalize
from .lattice import fcc_lattice_constant
from .potential import lj_calculator, particle_labels
from .sweep import run_sweep
from .trajectory import to_universe

__all__ = ["colliding_pair", "lj_sphere", "fcc_lattice_constant", "CollisionResult", "NVESettings", "collide",
           "run_collision", "thermalize", "lj_calculator", "particle_labels", "run_sweep", "to_universe"]
