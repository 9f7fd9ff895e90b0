"""Atomistic stage: Lennard-Jones fcc nanoparticles colliding head-on, integrated by LAMMPS through ASE (LJ units)."""
from .build import colliding_pair, lj_sphere
from .collision import CollisionResult, NVESettings, collide, run_collision, thermalize
from .lattice import fcc_lattice_constant

__all__ = ["colliding_pair", "lj_sphere", "fcc_lattice_constant", "CollisionResult", "NVESettings", "collide",
           "run_collision", "thermalize"]
