"""Rolling and twisting moments of an adhesive pair held in contact (issue 25), real LAMMPS relaxations."""
import math

import numpy as np
import pytest

from multiscale.atomistic.moments import contact_moments
from multiscale.errors import ParameterError


@pytest.fixture(scope="module")
def moments():
    """R = 3, cut 2.5, the contact thermalised 500 steps: epsilon_cross 0.2 and 0.5 (~3 s each)."""
    return {eps: contact_moments(3.0, eps, contact_steps=500, max_turn=40.0) for eps in (0.2, 0.5)}


def test_the_contact_resists_rolling_and_twisting_up_to_a_peak(moments):
    for res in moments.values():
        for mode in ("rolling", "twisting"):
            r = res[mode]
            m = np.asarray(r["curve"]["moment"])
            assert r["peaked"] and r["critical_moment"] == pytest.approx(m.max()) and r["stiffness"] > 0
            assert 0 < r["at_angle"] < 40.0 and m[-1] < m.max()  # it gave way within the turn
            e, a = np.asarray(r["curve"]["energy"]), np.radians(r["curve"]["angle"])
            assert np.allclose(m[1:], np.diff(e) / np.diff(a), rtol=1e-12)  # M = dE/dtheta, virtual work


def test_a_stronger_adhesion_resists_more(moments):
    """Both critical moments grow with the cross interaction's depth (0.2 -> 0.5 epsilon), and for twisting nearly
    in proportion: the facets' registry, held by the cross interaction, gives way."""
    weak, strong = moments[0.2], moments[0.5]
    assert strong["rolling"]["critical_moment"] > 1.2 * weak["rolling"]["critical_moment"]
    assert 1.5 < strong["twisting"]["critical_moment"] / weak["twisting"]["critical_moment"] < 2.5


@pytest.mark.parametrize("kw, name", [({"modes": ["sliding"]}, "modes"), ({"step": 0.0}, "step"),
                                      ({"epsilon_cross": 0.0}, "epsilon_cross"), ({"max_turn": 100.0}, "max_turn")])
def test_bad_moment_inputs_are_refused_before_lammps(kw, name):
    args = dict(radius=3.0, epsilon_cross=0.2, contact_steps=0) | kw
    with pytest.raises(ParameterError, match=name):
        contact_moments(**args)


def test_only_the_modes_asked_are_measured():
    res = contact_moments(3.0, 0.2, contact_steps=0, modes=["twisting"], max_turn=2.0)
    assert "twisting" in res and "rolling" not in res and math.isfinite(res["twisting"]["critical_moment"])
