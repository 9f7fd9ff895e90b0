"""Shared fixtures: small real LAMMPS runs and chains, made once per session (read them, copy before changing)."""
import os
from dataclasses import dataclass
from pathlib import Path

import pytest

from multiscale.atomistic import colliding_pair, thermalize
from multiscale.cli import main

#: Cost estimates in tests at the reference day's rates, in this process and the ones it starts (the probe that
#: measures this machine's speed is tested in tests/test_machine.py).
os.environ.setdefault("MULTISCALE_MACHINE_SPEED", "1")

#: The small chain's sweep: R = 3 sigma, 6 speeds x 2 seeds, 300 NVT steps (sigma, sigma/tau, steps).
R3_SWEEP = ["sweep", "--radius", "3", "--velocities", "0.1,0.4,0.8,1.2,1.8,2.5", "--seeds", "2",
            "--thermostat-steps", "300"]


@dataclass(frozen=True)
class Chain:
    """A finished sweep -> fit -> calibration -> hand-off chain: its root folder, sweep folder and hand-off file."""
    root: Path
    sweep: Path
    handoff: Path


@pytest.fixture(scope="session")
def small_hot_pair():
    """R = 3 sigma pair (2 x 135 atoms) thermalised 1,000 steps at T = 0.02 (seed 7)."""
    return thermalize(colliding_pair(3.0), temperature=0.02, steps=1000, seed=7)


@pytest.fixture(scope="session")
def adhesive_sweep(tmp_path_factory):
    """(the sweep result, its folder): R = 3 particles with an LJ cross interaction of depth 0.05 (cut 2.5), one
    seed, 500 NVT steps: stuck at 0.2, bouncing at 0.5-2 sigma/tau. Tests write into its store, never change it."""
    from multiscale.atomistic.sweep import run_sweep
    folder = tmp_path_factory.mktemp("adhesive") / "sw"
    sweep = run_sweep(3.0, [0.2, 0.5, 0.8, 1.2, 2.0], 1, folder, thermostat_steps=500, epsilon_cross=0.05,
                      progress=False, plots=False, workers=2)
    return sweep, folder


@pytest.fixture(scope="session")
def r3_chain(tmp_path_factory) -> Chain:
    """The R = 3 chain through the CLI (:data:`R3_SWEEP`, then ``fit-dissipation``), built once for the whole
    suite: tests may add records to its store (a rerun, another fit) but restore anything they change."""
    root = tmp_path_factory.mktemp("r3_chain")
    assert main([*R3_SWEEP, "--workers", "2", "--out", str(root / "sweep"), "--json"]) == 0
    assert main(["fit-dissipation", str(root / "sweep"), "--out", str(root / "handoff.json"), "--json"]) == 0
    return Chain(root, root / "sweep", root / "handoff.json")
