"""Fragments of known configurations, ensemble statistics, bond-removal U-shape, and the power-law MLE."""
import numpy as np
import pytest

from multiscale.errors import ParameterError
from multiscale.mesoscale.aggregate import generate
from multiscale.mesoscale.fragments import find_fragments, link_pairs, size_distribution
from multiscale.statistics import fit_power_law


def chain(n, start, direction=(1.0, 0.0, 0.0), spacing=1.0):
    return np.asarray(start, float) + spacing * np.outer(np.arange(n), direction)


def test_separated_chains_touching_pairs_and_a_ring():
    ring = 12
    theta = 2 * np.pi * np.arange(ring) / ring
    radius = 0.5 / np.sin(np.pi / ring)  # neighbours exactly one diameter apart
    parts = [chain(5, (0, 0, 0)), chain(3, (0, 10, 0)), chain(2, (20, 0, 0)), chain(2, (20, 10, 0)),
             np.array([[40.0, 40.0, 40.0]]),
             np.c_[radius * np.cos(theta) + 60, radius * np.sin(theta), np.zeros(ring)]]
    x = np.vstack(parts)
    f = find_fragments(x, 0.5)
    assert f.sizes.tolist() == [12, 5, 3, 2, 2, 1]
    assert f.largest == 12 and f.monomers == 1 and f.n_fragments == 6
    assert f.n_links == 12 + 4 + 2 + 1 + 1  # a ring of 12 has 12 bonds
    assert f.shattering_degree == pytest.approx(13 / 25)
    assert np.all(f.labels[-ring:] == 0)  # the ring is the largest fragment


def test_link_distance_bridges_small_gaps_only():
    x = chain(4, (0, 0, 0), spacing=1.001)  # gaps of 0.001 d
    assert find_fragments(x, 0.5).n_fragments == 4
    assert find_fragments(x, 0.5, link_distance=0.0011).n_fragments == 1
    polydisperse = np.array([[0, 0, 0], [0.8, 0, 0], [3, 0, 0]])
    assert find_fragments(polydisperse, [0.5, 0.3, 0.5]).sizes.tolist() == [2, 1]


def test_lammps_contact_list_can_replace_the_distance_search():
    x = chain(6, (0, 0, 0))
    assert find_fragments(x, 0.5, pairs=np.array([[0, 1], [1, 2], [4, 5]])).sizes.tolist() == [3, 2, 1]


def test_bad_input_refused():
    with pytest.raises(ParameterError, match="radii"):
        link_pairs(chain(3, (0, 0, 0)), -0.5)
    with pytest.raises(ParameterError, match="link_distance"):
        link_pairs(chain(3, (0, 0, 0)), 0.5, link_distance=-1.0)


def test_size_distribution_mean_and_std():
    a = find_fragments(np.vstack([chain(3, (0, 0, 0)), chain(1, (10, 0, 0)), chain(1, (20, 0, 0))]), 0.5)
    b = find_fragments(np.vstack([chain(2, (0, 0, 0)), chain(2, (10, 0, 0)), chain(1, (20, 0, 0))]), 0.5)
    k, mean, std, n = size_distribution([a, b])
    assert k.tolist() == [1, 2, 3] and n == 2
    np.testing.assert_allclose(mean, [(2 / 3 + 1 / 3) / 2, (0 + 2 / 3) / 2, (1 / 3 + 0) / 2])
    np.testing.assert_allclose(std, np.std([[2 / 3, 0, 1 / 3], [1 / 3, 2 / 3, 0]], axis=0, ddof=1))
    k, mean, _, _ = size_distribution([a, b], exclude_largest=True)
    assert k.tolist() == [1, 2]


def test_random_bond_removal_on_a_tree_is_u_shaped():
    """Removing one bond of a tree-like fractal aggregate splits it into k and N - k; over all bonds the size of
    the pieces is U-shaped (most bonds are near the tips: Drossinos et al., Aerosol Sci. Technol. 2019)."""
    atoms = generate(512, 1.8, 1.3, "pca", seed=11)
    pairs = link_pairs(atoms.positions, 0.5)
    assert len(pairs) == 511  # pca builds a tree: N - 1 bonds
    pieces = []
    for b in range(len(pairs)):
        f = find_fragments(atoms.positions, 0.5, pairs=np.delete(pairs, b, axis=0))
        pieces.extend(f.sizes.tolist())
    hist = np.bincount(pieces, minlength=512)[1:512]  # pieces of 1 .. 511 spheres
    edge = hist[:26].sum() + hist[-26:].sum()  # pieces within 5 % of either end
    middle = hist[230:281].sum()  # the middle 10 %
    assert edge > 20 * max(middle, 1)
    assert hist[0] == hist[-1] and hist[0] == max(hist)  # the commonest cut frees one monomer


@pytest.mark.parametrize("alpha", [1.7, 2.5])
def test_power_law_mle_recovers_alpha(alpha):
    rng = np.random.default_rng(5)
    support = np.arange(1, 100_001)
    p = support ** -alpha / np.sum(support ** -alpha)
    sizes = rng.choice(support, size=5000, p=p)
    fit = fit_power_law(sizes)
    assert fit.ci95[0] < alpha < fit.ci95[1]
    assert fit.stderr < 0.05 and fit.ks < 0.02
    trunc = fit_power_law(sizes, 1, 50)
    assert abs(trunc.alpha - alpha) < 3 * trunc.stderr and trunc.x_max == 50


def test_power_law_refuses_unusable_data():
    with pytest.raises(ParameterError):
        fit_power_law([3, 3, 3])
    with pytest.raises(ParameterError):
        fit_power_law([0, 1, 2])


def test_link_distance_from_the_contact_law():
    from multiscale.contact import lammps_detach
    from multiscale.mesoscale.fragments import TOUCH_TOLERANCE, contact_link_distance
    from multiscale.mesoscale.material import REPORT_REGIME
    d = contact_link_distance(REPORT_REGIME, "jkr")
    assert d == pytest.approx(-lammps_detach(REPORT_REGIME.pair_contact()).overlap) and d > 0
    assert contact_link_distance(REPORT_REGIME, "dmt") == TOUCH_TOLERANCE
    # two spheres pulled apart to just inside / outside the JKR range
    for gap, expected in ((0.99 * d, 1), (1.01 * d, 2)):
        x = np.array([[0.0, 0, 0], [1.0 + gap, 0, 0]])
        assert find_fragments(x, 0.5, link_distance=d).n_fragments == expected
