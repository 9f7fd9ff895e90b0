"""multiscale: aerosol-particle physics from Lennard-Jones atoms to DEM clusters, on LAMMPS and ASE."""
__version__ = "0.1.0"
