"""The elastic loading curve of a collision and the contact modulus it gives (LJ units: energies in epsilon,
lengths in sigma, moduli in epsilon/sigma^3).

During loading the relative normal kinetic energy of the two centres of mass, K_n = m* (v_z1 - v_z2)^2 / 2 with
m* = M/2, goes into the contact; the approach delta is the time integral of v_z1 - v_z2 from the first sample with
an inter-particle pair inside the cutoff. A Hertz contact stores U = (8/15) E* sqrt(R*) delta^(5/2) (Johnson,
Contact Mechanics (1985), eq. 4.23 integrated), R* = R/2 for two equal spheres; the least-squares E* of
U(delta) = K_n(0) - K_n(delta - delta0) over the loading branch is the collision's effective contact modulus
(scipy ``curve_fit``, with the contact onset delta0 between the last free and the first touching sample).
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import curve_fit

from .budget import EnergyBudget

#: The free exponent is fitted to the loading points beyond this fraction of the largest approach.
MIN_APPROACH_FRACTION = 0.2
#: Fewest loading samples a fit needs.
MIN_SAMPLES = 5


def loading_fit(budget: EnergyBudget, radius: float) -> dict | None:
    """Hertz fit of one collision's loading curve (module docstring).

    Parameters
    ----------
    budget : EnergyBudget
        The sampled NVE stage (LJ units), particle 0 moving +z, particle 1 -z; atom mass 1 m.
    radius : float
        Particle radius R, sigma (R* = R / 2).

    Returns
    -------
    dict or None
        ``modulus``: E*, epsilon/sigma^3; ``exponent``: the free least-squares exponent of U ~ delta^n (5/2 for
        Hertz, 2 for a contact whose stiffness grows as slowly as a flat facet's), dimensionless; ``max_approach``:
        the largest approach from the onset, sigma; ``onset``: delta0, sigma; ``samples``: the loading samples
        fitted, count. None when the particles never touched, the loading branch has fewer than
        :data:`MIN_SAMPLES` + 1 samples, or the fit does not converge.
    """
    touching = np.flatnonzero(budget.inter > 0)
    if touching.size == 0:
        return None
    i0 = max(int(touching[0]) - 1, 0)  # the last sample before contact: K_n there is the energy brought in
    v_rel = budget.vz1 - budget.vz2
    turn = np.flatnonzero(v_rel[i0:] <= 0)
    j = i0 + (int(turn[0]) if turn.size else v_rel.size - 1 - i0)
    t, v = budget.time[i0:j + 1], v_rel[i0:j + 1]
    approach = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    mass = budget.n1 / 2.0  # m* of two equal particles of n1 atoms of mass 1
    stored = 0.5 * mass * (v[0] ** 2 - v ** 2)
    if approach.size < MIN_SAMPLES + 1:
        return None
    # contact began between the last free sample and the first touching one: fit its offset delta0 with E*
    d_first = float(approach[1])

    def hertz(d, amplitude, d0):
        return amplitude * np.clip(d - d0, 0.0, None) ** 2.5
    guess = stored[-1] / max(approach[-1], 1e-12) ** 2.5
    try:
        (amplitude, d0), _ = curve_fit(hertz, approach[1:], stored[1:], p0=[max(guess, 1e-12), 0.5 * d_first],
                                       bounds=([0.0, 0.0], [np.inf, d_first]))
    except (RuntimeError, ValueError):  # no convergence, or a degenerate branch: no modulus from this collision
        return None
    d, u = approach[1:] - d0, stored[1:]
    use = (d > MIN_APPROACH_FRACTION * d.max()) & (u > 0)
    if int(np.sum(use)) < MIN_SAMPLES:
        return None
    exponent = float(np.polyfit(np.log(d[use]), np.log(u[use]), 1)[0])
    return {"modulus": float(amplitude) * 15.0 / (8.0 * np.sqrt(radius / 2.0)), "exponent": exponent,
            "max_approach": float(d.max()), "onset": float(d0), "samples": int(approach.size - 1)}


__all__ = ["MIN_APPROACH_FRACTION", "MIN_SAMPLES", "loading_fit"]
