"""The fragment-size exponent a reviewer accepts (Clauset, Shalizi & Newman 2009): range by KS, bootstrap p-value and
interval, likelihood ratios, "no fit" with its reason instead of a bound, and alpha against speed weighted by the
intervals. Synthetic sizes from known laws, fixed seeds; sizes are sphere counts."""
import json
import math

import numpy as np
import pytest

from multiscale.errors import ParameterError
from multiscale.mesoscale.ensemble import fit_alpha, speed_statistics, statistics
from multiscale.statistics.powerlaw import MIN_NON_MONOMER, fit_power_law, fit_power_law_clauset

KEYS = {"value", "ci", "x_min", "x_max", "p_value", "n_fragments_fitted", "vs_lognormal", "vs_exponential", "reason",
        "n_fragments", "n_non_monomer"}


def power_law_sample(alpha, top, n, seed):
    """n sizes of P(N) ~ N^-alpha on [1, top] by the inverse CDF."""
    support = np.arange(1, top + 1)
    cdf = np.cumsum(support ** -alpha)
    return support[np.searchsorted(cdf / cdf[-1], np.random.default_rng(seed).random(n), side="right")]


def test_a_power_law_is_recovered_with_an_interval_that_holds_it_and_passes_its_tests():
    fit = fit_power_law_clauset(power_law_sample(2.5, 200, 5000, seed=11), n_bootstrap=60, rng=1)
    assert abs(fit.value - 2.5) < 0.1 and fit.ci[0] < 2.5 < fit.ci[1]
    assert fit.x_min == 1 and fit.x_max >= 50 and fit.n_fragments_fitted > 4900  # the scan keeps the whole law
    assert fit.p_value > 0.1
    assert fit.vs_exponential.ratio > 0 and fit.vs_exponential.p_value < 0.05
    assert fit.reason is None and fit.n_bootstrap == (60, 60, 60)
    d = fit.to_dict()
    assert set(d) >= KEYS and d["ci95"] == d["ci"] and set(d["vs_lognormal"]) >= {"ratio", "p_value"}
    json.dumps(d, allow_nan=False)


def test_an_exponential_is_rejected_over_all_sizes_and_the_free_scan_leaves_its_head_out():
    sizes = np.random.default_rng(5).geometric(0.5, 5000)  # P(N) = 2^-N, N >= 1
    whole = fit_power_law_clauset(sizes, x_min_choices=[1], n_bootstrap=60, rng=2)
    assert whole.x_min == 1 and whole.p_value < 0.1
    assert whole.vs_exponential.ratio < 0 and whole.vs_exponential.p_value < 0.05
    free = fit_power_law_clauset(sizes, n_bootstrap=0)
    assert free.x_min > 1 and free.ci is None and free.p_value is None  # no bootstrap asked for


def test_one_dimer_among_3000_monomers_is_no_fit_with_the_counts():
    fit = fit_power_law_clauset([1] * 3000 + [2], rng=0)
    assert fit.value is None and fit.ci is None and fit.p_value is None
    assert "1 dimer among 3,001 fragments" in fit.reason and f"(1 < {MIN_NON_MONOMER})" in fit.reason
    assert fit.to_dict()["n_non_monomer"] == 1 and set(fit.to_dict()) >= KEYS
    assert fit_power_law_clauset([]).reason.startswith("no non-monomer fragment among 0 fragments")
    assert "at least 2 distinct sizes" in fit_power_law_clauset([2] * 30).reason


def test_an_exponent_beyond_the_search_is_no_fit_not_the_bound():
    fit = fit_power_law_clauset([1] * 100_000 + [2] * 10 + [3] * 2, n_bootstrap=5, rng=0)  # alpha ~ 13
    assert fit.value is None and "bound" in fit.reason and "12 non-monomer" in fit.reason


def test_fit_power_law_raises_at_a_bound_instead_of_returning_it():
    with pytest.raises(ParameterError, match="bound alpha = 10"):
        fit_power_law([1] * 3000 + [2])  # alpha = log2(3000) = 11.6 > 10: was returned as 10.000
    with pytest.raises(ParameterError, match="bound alpha = 10"):
        fit_power_law([1] * 3000 + [2], 1, 2)
    with pytest.raises(ParameterError, match="bound alpha = -5"):
        fit_power_law([1] + [2] * 1000, 1, 2)  # alpha = -log2(1000) < -5
    assert fit_power_law([1] * 30 + [2] * 5, 1, 2).alpha == pytest.approx(math.log2(6), abs=1e-6)


def test_two_sizes_fix_alpha_but_allow_no_test():
    fit = fit_power_law_clauset([1] * 500 + [2] * 30, n_bootstrap=40, rng=3)
    assert fit.value == pytest.approx(math.log2(500 / 30), abs=1e-6) and (fit.x_min, fit.x_max) == (1, 2)
    assert fit.ci[0] < fit.value < fit.ci[1] and fit.p_value is None and fit.vs_exponential is None
    assert "two sizes only" in fit.note


def test_bad_options_are_refused():
    with pytest.raises(ParameterError, match="x_max_choices"):
        fit_power_law_clauset([1, 2, 3], x_max_choices="largest")
    with pytest.raises(ParameterError, match="sizes"):
        fit_power_law_clauset([1, 2.5])


def _runs(velocity, sizes_per_run):
    return [dict(outcome="break-up", n_spheres=200, largest_fragment=200 - sum(s), ejected_sizes=list(s),
                 velocity=velocity) for s in sizes_per_run]


def test_speed_statistics_always_give_the_object_and_fit_alpha_skips_the_unfitted():
    rng = np.random.default_rng(7)
    runs = _runs(0.5, [[], [1, 1]])  # nothing to fit
    for v, alpha in ((2.0, 3.5), (5.0, 3.0), (10.0, 2.6)):
        runs += _runs(v, [power_law_sample(alpha, 12, 60, seed=int(rng.integers(1 << 30))).tolist()
                          for _ in range(5)])  # five runs: their resamples (the interval's) are not degenerate
    stats = statistics(runs)
    assert [r["velocity"] for r in stats] == [0.5, 2.0, 5.0, 10.0]
    slow = stats[0]
    assert set(slow["alpha"]) >= KEYS and slow["alpha"]["value"] is None
    assert slow["alpha_note"] == slow["alpha"]["reason"] and "among 2 fragments" in slow["alpha_note"]
    assert f"(0 < {MIN_NON_MONOMER})" in slow["alpha_note"]
    for r in stats[1:]:
        a = r["alpha"]
        assert set(a) >= KEYS and a["value"] > 1 and a["ci"][0] < a["value"] < a["ci"][1] and "alpha_note" not in r
        assert a["x_min"] >= 1 and a["x_max"] <= 12 and 0 <= a["p_value"] <= 1
    assert speed_statistics(runs[2:7]) == stats[1]  # the seeded bootstrap: same runs, same statistics
    json.dumps(stats, allow_nan=False)
    fit = fit_alpha(stats)
    assert fit["points"] == 3 and fit["power_law"]["points"] == 3 and fit["log_linear"]["few_points"]
    assert {"exponent", "stderr", "prefactor", "report_exponent"} <= set(fit)
    assert fit_alpha(stats[:3]) is None  # two fitted speeds are too few


def _rows(velocities, alphas, sigma):
    return [dict(velocity=v, alpha=dict(value=a, ci=[a - 1.96 * sigma, a + 1.96 * sigma])) for v, a in
            zip(velocities, alphas, strict=True)]


def test_the_two_weighted_models_recover_their_laws():
    v = np.array([1.0, 2.0, 4.0, 8.0, 16.0, 32.0])
    rows = _rows(v, 2 + 0.5 * np.log(v), 0.01) + [dict(velocity=64.0, alpha=dict(value=None, reason="no fit"))]
    fit = fit_alpha(rows)
    log = fit["log_linear"]
    assert log["parameters"]["c0"] == pytest.approx(2.0, abs=1e-6)
    assert log["parameters"]["c1"] == pytest.approx(0.5, abs=1e-6)
    assert log["stderr"]["c1"] == pytest.approx(0.01 / math.sqrt(np.sum((np.log(v) - np.log(v).mean()) ** 2)))
    assert log["chi2"] < 1e-6 and log["dof"] == 4 and not log["few_points"] and fit["points"] == 6
    assert fit["power_law"]["chi2"] > 100  # a power law in v does not follow a logarithm within 0.01
    power = fit_alpha(_rows(v, 2 * v ** 0.3, 0.01))["power_law"]
    assert power["parameters"]["A"] == pytest.approx(2.0, abs=1e-6)
    assert power["parameters"]["b"] == pytest.approx(0.3, abs=1e-6)
    assert power["chi2"] < 1e-6 and power["chi2_p"] > 0.99 and power["stderr"]["b"] < 0.01
    three = fit_alpha(_rows(v[:3], 2 + 0.5 * np.log(v[:3]), 0.01))["log_linear"]
    assert three["few_points"] and three["note"] == "hardly more points than parameters"
