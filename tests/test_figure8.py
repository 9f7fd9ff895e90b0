"""The report's Figure 8 estimator and intervals that resample runs, not fragments (issue 26)."""
import math

import numpy as np
import pytest

from multiscale.errors import ParameterError
from multiscale.mesoscale.ensemble import speed_statistics
from multiscale.statistics import fit_power_law_clauset, report_estimator

#: One run whose ejected sizes 1..4 come 144 / N^2 times: fractions exactly proportional to N^-2.
SQUARE_LAW = [1] * 144 + [2] * 36 + [3] * 16 + [4] * 9


def test_an_exact_power_law_gives_its_exponent():
    (w,) = report_estimator([SQUARE_LAW] * 3, windows=[(1, 4)], n_resamples=50, rng=1)
    assert w["value"] == pytest.approx(2.0, abs=1e-12) and w["sizes_used"] == [1, 2, 3, 4]
    assert w["ci"] == pytest.approx([2.0, 2.0], abs=1e-12)  # identical runs: every resample of runs is the same


def test_fractions_are_averaged_per_run_and_runs_without_fragments_are_left_out():
    """Run A ejects 100 monomers, run B a monomer and a dimer: per run f1 = 1 and 1/2, f2 = 0 and 1/2, so the mean
    curve is (3/4, 1/4) and alpha = log 3 / log 2; pooling the fragments would give log 101 / log 2."""
    (w,) = report_estimator([[1] * 100, [1, 2], []], windows=[(1, 2)], n_resamples=0)
    assert w["value"] == pytest.approx(math.log(3) / math.log(2), rel=1e-12)
    assert w["runs_used"] == 2 and w["ci"] is None and w["resamples_used"] == 0


def test_a_window_with_fewer_than_two_sizes_has_no_value():
    (a, b) = report_estimator([[1, 1, 1]], windows=[(1, 5), (2, 5)], n_resamples=10, rng=2)
    assert a["value"] is None and a["sizes_used"] == [1] and b["value"] is None and b["sizes_used"] == []


def test_the_interval_resamples_runs_not_fragments():
    """Runs that differ give an interval of positive width around the value, from resamples of runs."""
    rng = np.random.default_rng(5)
    runs = [rng.zipf(2.2, size=int(rng.integers(5, 40))).clip(max=50).tolist() for _ in range(30)]
    w = report_estimator(runs, n_resamples=400, rng=3)[1]
    assert w["sizes"] == [1, 10] and w["ci"][0] < w["value"] < w["ci"][1] and w["resamples_used"] == 400
    assert report_estimator(runs, n_resamples=400, rng=3) == report_estimator(runs, n_resamples=400, rng=3)


@pytest.mark.parametrize("sets,windows,name", [([[0, 1]], [(1, 5)], "size_sets"), ([[1.5]], [(1, 5)], "size_sets"),
                                               ([[1, 2]], [(3, 3)], "windows"), ([[1, 2]], [(0, 4)], "windows")])
def test_bad_estimator_inputs_are_refused(sets, windows, name):
    with pytest.raises(ParameterError, match=name):
        report_estimator(sets, windows=windows)


def test_the_clauset_interval_resamples_runs_when_it_is_told_them():
    """Identical runs: every resample of runs pools the same fragments, so the interval has no width; resampling the
    fragments themselves (no groups) gives a positive width on the same data."""
    run = (np.random.default_rng(7).zipf(2.0, 60).clip(max=40)).tolist()
    by_runs = fit_power_law_clauset(run * 5, groups=[run] * 5, n_bootstrap=40, rng=1)
    by_fragments = fit_power_law_clauset(run * 5, n_bootstrap=40, rng=1)
    assert by_runs.value == by_fragments.value and by_runs.ci[0] == by_runs.ci[1] == pytest.approx(by_runs.value)
    assert by_fragments.ci[1] - by_fragments.ci[0] > 0.02
    with pytest.raises(ParameterError, match="groups"):
        fit_power_law_clauset(run * 5, groups=[run] * 4)


def test_the_campaign_curve_is_the_estimators_curve():
    """speed_statistics' fraction_mean (figure8.png, the report's Figure 8) averages over the runs that ejected
    something, as the estimator does: an empty run changes neither curve nor slope."""
    runs = [dict(outcome="break-up", n_spheres=50, largest_fragment=50 - sum(s), ejected_sizes=s, velocity=1.0)
            for s in ([1, 1, 2], [1, 3], [2, 2, 1, 1], [])]
    with_empty, without = speed_statistics(runs), speed_statistics(runs[:3])
    assert with_empty["fraction_runs"] == without["fraction_runs"] == 3
    assert with_empty["fraction_mean"] == without["fraction_mean"]
    assert with_empty["fraction_mean"][:3] == pytest.approx([(2 / 3 + 1 / 2 + 1 / 2) / 3, (1 / 3 + 1 / 2) / 3,
                                                            (1 / 2) / 3])
    assert with_empty["report_estimator"][0]["value"] == without["report_estimator"][0]["value"]
