"""Mesoscale stage: DEM spheres with JKR/DMT/Hertz contacts in LAMMPS GRANULAR (DEM reduced units, see
:class:`multiscale.units.DEMUnits`: d = 1, m = 1, time sqrt(d/g))."""
