"""Fractal aggregates: the fractal law per aggregate and over ensembles, contacts, errors, files and the CLI."""
import json

import ase.io
import numpy as np
import pytest

from multiscale.cli import main
from multiscale.errors import ParameterError
from multiscale.mesoscale.aggregate import AggregationError, generate, write_aggregate
from multiscale.mesoscale.morphology import (describe, fit_fractal_dimension, pair_correlation_dimension,
                                             radius_of_gyration)

SIZES = np.geomspace(48, 768, 20).astype(int)


@pytest.mark.parametrize("method,df", [("pca", 1.8), ("pca", 2.05), ("pca", 2.3), ("cca", 1.8), ("cca", 2.05),
                                       ("cca", 2.3)])
def test_tuned_modes_recover_df_over_20_aggregates(method, df):
    kf = 1.3
    ns, rgs = [], []
    for k, n in enumerate(SIZES):
        atoms = generate(int(n), df, kf, method, seed=k)
        m = describe(atoms.positions, atoms.arrays["radius"], df, kf)
        assert m.fractal_law_ratio == pytest.approx(1.0, abs=0.01)
        assert m.n_components == 1 and m.max_overlap <= 1e-9
        ns.append(n)
        rgs.append(m.radius_of_gyration)
    fit = fit_fractal_dimension(ns, rgs, 0.5)
    assert fit.fractal_dimension == pytest.approx(df, abs=0.05)
    assert fit.prefactor == pytest.approx(kf, rel=0.05)


def test_ballistic_cca_is_near_1p9():
    growth = np.vstack([generate(512, method="bcca", seed=s).info["growth"] for s in range(20)])
    growth = growth[growth[:, 0] >= 16]
    fit = fit_fractal_dimension(growth[:, 0], growth[:, 1], 0.5)
    assert 1.8 <= fit.fractal_dimension <= 2.0


def test_requested_overlap_is_the_contact_and_nothing_overlaps_more():
    overlap = 0.01
    atoms = generate(300, 2.05, 1.3, "cca", seed=4, overlap=overlap)
    m = describe(atoms.positions, 0.5, 2.05, 1.3, contact_distance=1.0 - overlap)
    assert m.max_overlap == pytest.approx(overlap, abs=1e-9)
    assert m.n_components == 1 and m.min_coordination >= 1
    d = np.linalg.norm(atoms.positions[:, None] - atoms.positions[None], axis=-1)
    assert d[np.triu_indices(300, 1)].min() >= 1.0 - overlap - 1e-9


def test_reproducible_from_seed_and_written_to_extxyz(tmp_path):
    a, b = generate(200, seed=9), generate(200, seed=9)
    np.testing.assert_array_equal(a.positions, b.positions)
    assert not np.array_equal(a.positions, generate(200, seed=10).positions)
    write_aggregate(a, tmp_path / "agg.extxyz")
    back = ase.io.read(tmp_path / "agg.extxyz")
    np.testing.assert_allclose(back.positions, a.positions, atol=1e-7)
    np.testing.assert_allclose(back.arrays["radius"], 0.5)
    assert back.info["method"] == "pca"


def test_inertia_radius_of_gyration():
    x = np.array([[0.0, 0, 0], [1.0, 0, 0]])
    assert radius_of_gyration(x) == pytest.approx(0.5)
    assert radius_of_gyration(x, 0.5, inertia=True) == pytest.approx(np.sqrt(0.25 + 0.6 * 0.25))


def test_pair_correlation_estimate_is_in_the_right_range():
    atoms = generate(2048, 1.8, 1.3, "pca", seed=2)
    assert 1.5 < pair_correlation_dimension(atoms.positions, 0.5) < 2.0


@pytest.mark.parametrize("kwargs,name", [(dict(n=0), "n"), (dict(n=10, fractal_dimension=1.0), "fractal_dimension"),
                                         (dict(n=10, fractal_dimension=3.0), "fractal_dimension"),
                                         (dict(n=10, prefactor=0.0), "prefactor"),
                                         (dict(n=10, method="dla"), "method"),
                                         (dict(n=10, overlap=-0.1), "overlap")])
def test_impossible_requests_refused(kwargs, name):
    with pytest.raises(ParameterError) as err:
        generate(**kwargs)
    assert err.value.name == name


def test_unreachable_law_ends_with_a_clear_error():
    with pytest.raises(AggregationError, match="not reachable"):
        generate(500, 2.05, 5.0, "pca", seed=1, attempts=200)


def test_aggregate_and_fragments_cli(tmp_path, capsys):
    out = tmp_path / "a.extxyz"
    assert main(["aggregate", "--n", "256", "--fractal-dimension", "1.8", "--prefactor", "1.3", "--method", "cca",
                 "--seed", "1", "--out", str(out), "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    for key in ("n", "fractal_dimension", "prefactor", "radius_of_gyration", "fractal_law_ratio", "n_components",
                "max_overlap", "mean_coordination"):
        assert key in res
    assert res["n"] == 256 and res["n_components"] == 1 and abs(res["fractal_law_ratio"] - 1) < 1e-9
    assert main(["fragments", str(out), "--json"]) == 0
    frag = json.loads(capsys.readouterr().out)
    assert frag["n_fragments"] == 1 and frag["sizes"] == [256] and frag["largest"] == 256 and frag["monomers"] == 0
