"""Fits of the atomistic coefficient of restitution e(v_coll) (LJ units: v in sigma/tau, e dimensionless).

Two forms, both an elastic plateau up to a yield speed v_y and a decay beyond it:

* ``thornton``: e0 times the elastic-perfectly-plastic result of Thornton (J. Appl. Mech. 64 (1997) 383), with
  x = v_y/v:  e = 1 for v <= v_y, else sqrt(6 sqrt3 / 5) sqrt(1 - x^2/6) [x / (x + 2 sqrt(6/5 - x^2/5))]^(1/4).
  Physically derived (onset of plasticity at a contact pressure limit), two parameters, decays as v^(-1/4).
* ``plateau_power``: e = e0 (1 + (v/v_y)^(2p))^(-1/2): the same plateau and an asymptotic power law v^-p with a free
  exponent (Johnson's v^(-1/4) is p = 1/4). LJ nanoparticles soften by heating as they deform (the report's Figure
  4), so their e falls faster than the fixed-exponent law.

The form with the lower Akaike information criterion (AIC = chi^2 + 2 k, weighted by the standard errors over seeds)
is chosen. Runs whose energy error exceeds 2 % of K_cm are left out (their budget is integration error).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import curve_fit

from ..errors import MultiscaleError, ParameterError

#: Runs are used when |energy error| <= this fraction of the initial centre-of-mass kinetic energy.
MAX_BUDGET_ERROR = 0.02


class FitError(MultiscaleError, ValueError):
    """The data cannot support the requested fit."""


def thornton(v, e0, v_y):
    """Thornton (1997) elastic-perfectly-plastic restitution, scaled by e0 (v, v_y in the same speed unit)."""
    v = np.asarray(v, dtype=float)
    x = np.clip(v_y / np.where(v > 0, v, np.inf), 0.0, 1.0)  # x = 1 on the elastic plateau (v <= v_y)
    shape = math.sqrt(6 * math.sqrt(3) / 5) * np.sqrt(1 - x * x / 6) * (x / (x + 2 * np.sqrt(6 / 5 - x * x / 5))) ** 0.25
    return e0 * np.where(v <= v_y, 1.0, shape)


def plateau_power(v, e0, v_y, p):
    """e0 (1 + (v/v_y)^(2p))^(-1/2)."""
    v = np.asarray(v, dtype=float)
    return e0 / np.sqrt(1.0 + (v / v_y) ** (2 * p))


FORMS = {"thornton": (thornton, ("e0", "v_y")), "plateau_power": (plateau_power, ("e0", "v_y", "p"))}


@dataclass
class DissipationFit:
    """One fitted form: parameters (names, values, covariance), valid speed range, residuals (data - fit), chi^2,
    AIC, and the data it was fitted to (speeds, means, standard errors, runs per speed)."""
    form: str
    names: tuple
    values: list
    covariance: list
    speed_range: tuple
    residuals: list
    chi2: float
    aic: float
    speeds: list
    means: list
    stderrs: list
    counts: list

    def __call__(self, v):
        return FORMS[self.form][0](v, *self.values)

    @property
    def uncertainties(self) -> list:
        return [math.sqrt(max(self.covariance[i][i], 0.0)) for i in range(len(self.values))]

    def to_dict(self) -> dict:
        return asdict(self)


def speed_table(runs: list[dict]):
    """(speeds, mean e, standard error, count) over usable runs; refuses NaN or missing values. Independent of
    the order of ``runs`` to the last bit (each speed's values are summed in sorted order)."""
    by_v: dict[float, list[float]] = {}
    for r in runs:
        e, v = r.get("restitution"), r.get("velocity")
        if e is None or v is None or not (math.isfinite(e) and math.isfinite(v)):
            raise FitError(f"run {r.get('record', '?')} has a missing or NaN restitution/velocity: refusing to fit")
        if r["energy_drift_abs"] <= MAX_BUDGET_ERROR * r["kinetic_cm_initial"]:
            by_v.setdefault(float(v), []).append(float(e))
    speeds = sorted(by_v)
    by_v = {v: sorted(by_v[v]) for v in speeds}  # the same values in any run order give the same bits
    means = [float(np.mean(by_v[v])) for v in speeds]
    counts = [len(by_v[v]) for v in speeds]
    stderr = [float(np.std(by_v[v], ddof=1) / math.sqrt(len(by_v[v]))) if len(by_v[v]) > 1 else math.nan
              for v in speeds]
    return speeds, means, stderr, counts


def fit_restitution(runs: list[dict], form: str | None = None) -> tuple[DissipationFit, list[DissipationFit]]:
    """Fit every form (or only ``form``) to the per-speed means, weighted by their standard errors (a floor of
    0.005 keeps a zero spread from dominating); return (chosen by AIC, all fits)."""
    if form is not None and form not in FORMS:
        raise ParameterError("form", form, f"one of {', '.join(FORMS)}")
    speeds, means, stderr, counts = speed_table(runs)
    if len(speeds) < 2:
        raise FitError(f"{len(speeds)} usable speed(s): a dissipation fit needs several speeds spanning the plateau "
                       "and the decay")
    sigma = np.array([s if math.isfinite(s) else 0.02 for s in stderr])
    sigma = np.maximum(sigma, 0.005)
    v, e = np.array(speeds), np.array(means)
    fits = []
    for name in ([form] if form else list(FORMS)):
        fn, names = FORMS[name]
        if len(speeds) <= len(names):
            if form:
                raise FitError(f"{len(speeds)} speeds for the {len(names)}-parameter form {name}: need more speeds")
            continue
        e0 = float(e[: max(1, len(e) // 3)].mean())
        v_y = float(v[np.argmax(e < 0.9 * e0)]) if np.any(e < 0.9 * e0) else float(v[-1])
        p0 = [e0, v_y] + ([1.0] if name == "plateau_power" else [])
        bounds = ([0.0, 1e-6 * v.min()] + ([0.01] if name == "plateau_power" else []),
                  [1.5, 1e3 * v.max()] + ([20.0] if name == "plateau_power" else []))
        try:
            popt, pcov = curve_fit(fn, v, e, p0=p0, sigma=sigma, absolute_sigma=True, bounds=bounds, maxfev=20000)
        except (RuntimeError, ValueError) as err:
            raise FitError(f"the {name} fit did not converge: {err}") from err
        resid = e - fn(v, *popt)
        chi2 = float(np.sum((resid / sigma) ** 2))
        fits.append(DissipationFit(name, names, popt.tolist(), pcov.tolist(), (float(v.min()), float(v.max())),
                                   resid.tolist(), chi2, chi2 + 2 * len(names), speeds, means, stderr, counts))
    if not fits:
        raise FitError(f"{len(speeds)} speeds are too few for any form (the smallest has 2 parameters)")
    return min(fits, key=lambda f: f.aic), fits


def plot_fit(chosen: DissipationFit, fits: list[DissipationFit], path) -> None:
    """Data (mean +- standard error) and every fitted form; the chosen one solid."""
    from ..plots import plt
    v = np.geomspace(chosen.speed_range[0], chosen.speed_range[1], 200)
    fig, ax = plt.subplots(figsize=(5.5, 4.0), constrained_layout=True)
    ax.errorbar(chosen.speeds, chosen.means, yerr=np.nan_to_num(chosen.stderrs), fmt="ko", capsize=3,
                label="LJ collisions (mean +- s.e.)")
    for f in fits:
        ax.plot(v, f(v), "-" if f is chosen else "--", label=f"{f.form} (AIC {f.aic:.1f})")
    ax.set_xscale("log")
    ax.set_xlabel(r"$v_{coll}$ [$\sigma/\tau$]")
    ax.set_ylabel("e")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    plt.close(fig)
