"""Adhesion from the atoms: the crystal's elastic constants, the work of adhesion of two half-crystals and the
pull-off of two particles, each against physics (lattice sums, Cauchy, quasi-static work), and the verb's refusals."""
import json

import numpy as np
import pytest
from ase.build import fcc100
from scipy.integrate import trapezoid

from multiscale.atomistic.adhesion import half_crystals, measure_adhesion, pull_off, work_of_adhesion
from multiscale.atomistic.elastic import elastic_constants
from multiscale.atomistic.lattice import _FCC_BASIS, fcc_cohesive_energy, fcc_lattice_constant, lj_pair_energy
from multiscale.atomistic.potential import lj_calculator
from multiscale.cli import main
from multiscale.errors import ParameterError

A = fcc_lattice_constant(2.5)


def _rigid_work_of_adhesion(eps: float, cut: float) -> float:
    """-sum of the cross pair energies across a (100) plane of the perfect crystal, per area (epsilon/sigma^2)."""
    total, n = 0.0, 8
    i, j = np.meshgrid(np.arange(-2 * n, 2 * n + 1), np.arange(-2 * n, 2 * n + 1))
    for k_low in range(0, -6, -1):
        for k_up in range(1, 7):
            on_site = (i + j + k_up - k_low) % 2 == 0
            r = np.sqrt((i[on_site] * A / 2) ** 2 + (j[on_site] * A / 2) ** 2 + ((k_up - k_low) * A / 2) ** 2)
            total += eps * lj_pair_energy(r, cut).sum()
    return -total * 2.0 / A ** 2  # 2 atoms per a^2 in a (100) layer


def _born_constants():
    """C11, C12, C44 of the zero-pressure fcc pair crystal from the lattice sum (Born & Huang 1954, ch. 3):
    C_ijkl = 1/(2 Omega) sum (phi'' - phi'/r) x_i x_j x_k x_l / r^2, Omega = a^3/4 (epsilon/sigma^3)."""
    cells = np.arange(-3, 4)
    grid = np.stack(np.meshgrid(cells, cells, cells, indexing="ij"), -1).reshape(-1, 1, 3)
    x = ((grid + _FCC_BASIS[None]) * A).reshape(-1, 3)
    r = np.linalg.norm(x, axis=1)
    x, r = x[(r > 1e-9) & (r < 2.5)], r[(r > 1e-9) & (r < 2.5)]
    d1, d2 = 4 * (-12 * r ** -13 + 6 * r ** -7), 4 * (156 * r ** -14 - 42 * r ** -8)
    b = (d2 - d1 / r) / r ** 2 / (2 * A ** 3 / 4)
    return (b * x[:, 0] ** 4).sum(), (b * x[:, 0] ** 2 * x[:, 1] ** 2).sum(), (b * x[:, 1] ** 2 * x[:, 2] ** 2).sum()


def test_elastic_constants_are_the_lattice_sums_and_obey_cauchy():
    el = elastic_constants()
    c11, c12, c44 = _born_constants()
    assert el["C11"] == pytest.approx(c11, rel=1e-5)
    assert el["C12"] == pytest.approx(c12, rel=1e-5)
    assert el["C44"] == pytest.approx(c44, rel=1e-5)
    assert el["C12"] == pytest.approx(el["C44"], rel=1e-5)  # Cauchy: central pairs, zero stress
    assert el["effective_modulus"] == pytest.approx(51.67, abs=0.01)  # the 51.7 from 97.7/55.6/55.6
    assert el["effective_modulus"] == pytest.approx(el["youngs_modulus"] / (2 * (1 - el["poisson"] ** 2)))


def test_a_periodic_slab_is_a_slab_not_a_cluster():
    """ase.build.fcc100 (pbc T, T, F): E = N e_coh + 2 A gamma, the unrelaxed gamma being half the rigid w."""
    slab = fcc100("Ar", size=(3, 3, 6), a=A, vacuum=5.0, orthogonal=True)
    slab.set_masses(np.ones(len(slab)))
    slab.calc = lj_calculator(slab)
    area = np.linalg.norm(np.cross(slab.cell[0], slab.cell[1]))
    gamma = (slab.get_potential_energy() - len(slab) * fcc_cohesive_energy(A)) / (2 * area)
    slab.calc.clean()
    assert gamma == pytest.approx(0.5 * _rigid_work_of_adhesion(1.0, 2.5), rel=1e-9)


def test_work_of_adhesion_against_the_lattice_sum_and_its_own_force_curve():
    weak, full = work_of_adhesion(0.2, 2.5), work_of_adhesion(1.0, 2.5)
    for res, eps in ((weak, 0.2), (full, 1.0)):
        rigid = _rigid_work_of_adhesion(eps, 2.5)
        assert 0.97 * rigid < res["work_of_adhesion"] < rigid  # relaxation only lowers it, by ~1 %
        assert res["separated"] and res["curve"]["force"][-1] == 0.0
    assert weak["work_integral"] == pytest.approx(weak["work_of_adhesion"], rel=2e-3)  # a stable, reversible path
    assert full["work_integral"] > 1.3 * full["work_of_adhesion"]  # the crystal cleaves: stored energy released
    assert full["equilibrium_separation"] == pytest.approx(A / 2, rel=1e-6)  # the perfect crystal's own spacing
    assert full["surface_energy"] == pytest.approx(0.5 * full["work_of_adhesion"])


def test_pull_off_of_two_small_particles_is_quasi_static_and_seed_robust():
    a, b = pull_off(3.0, 0.2, 2.5, seed=1), pull_off(3.0, 0.2, 2.5, seed=2)
    c = a["curve"]
    work = -trapezoid(c["force"], c["displacement"])
    assert a["separated"] and c["force"][-1] == 0.0
    assert work == pytest.approx(c["energy"][-1] - c["energy"][0], rel=2e-3)
    assert a["pull_off_force"] == pytest.approx(-min(c["force"]))
    assert b["pull_off_force"] == pytest.approx(a["pull_off_force"], rel=0.05)


def test_measure_adhesion_compares_with_jkr_and_dmt(tmp_path):
    res = measure_adhesion(3.0, 0.2, 2.5, contact_steps=0)
    w, rs = res["work_of_adhesion"], 1.5
    assert res["jkr_pull_off_force"] == pytest.approx(1.5 * np.pi * w * rs)
    assert res["dmt_pull_off_force"] == pytest.approx(2.0 * np.pi * w * rs)
    mu = (rs * w ** 2 / (res["effective_modulus"] ** 2 * res["equilibrium_separation"] ** 3)) ** (1 / 3)
    assert res["tabor"] == pytest.approx(mu)
    assert res["regime"] == ("dmt" if mu < 0.1 else "transition")


@pytest.mark.parametrize("argv, flag", [
    (["--epsilon-cross", "0"], "--epsilon-cross"), (["--epsilon-cross", "-1"], "--epsilon-cross"),
    (["--cutoff-cross", "1.12"], "--cutoff-cross"), (["--cutoff-cross", str(2 ** (1 / 6))], "--cutoff-cross"),
    (["--radius", "1"], "--radius"), (["--seed", "0"], "--seed"), (["--temperature", "3"], "--temperature"),
])
def test_adhesion_refuses_what_cannot_adhere_before_any_run(capsys, argv, flag):
    args = ["adhesion", "--radius", "3", *argv] if argv[0] != "--radius" else ["adhesion", *argv]
    assert main(args) == 2
    assert flag in capsys.readouterr().err


def test_adhesion_json_contract(capsys, tmp_path):
    assert main(["adhesion", "--radius", "3", "--epsilon-cross", "0.2", "--contact-steps", "0", "--json",
                 "--out", str(tmp_path / "a")]) == 0
    out = json.loads(capsys.readouterr().out)
    for key in ("work_of_adhesion", "pull_off_force", "tabor", "units", "regime", "effective_modulus"):
        assert key in out
    assert out["units"] == "lj" and out["work_of_adhesion"] > 0 and out["pull_off_force"] > 0
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["adhesion.json", "pull_off.csv", "slabs.csv"]


def test_half_crystals_carry_their_cross_interaction():
    slab = half_crystals(0.3, 2.0)
    assert slab.info["epsilon_cross"] == 0.3 and slab.info["cutoff_cross"] == 2.0
    assert list(slab.pbc) == [True, True, False]
    with pytest.raises(ParameterError, match="cutoff_cross"):
        half_crystals(1.0, 1.0)
