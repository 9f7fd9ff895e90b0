"""Shared fixtures: small real LAMMPS runs, made once per session."""
import pytest

from multiscale.atomistic import colliding_pair, thermalize


@pytest.fixture(scope="session")
def small_hot_pair():
    """R = 3 sigma pair (2 x 135 atoms) thermalised 1,000 steps at T = 0.02 (seed 7)."""
    return thermalize(colliding_pair(3.0), temperature=0.02, steps=1000, seed=7)
