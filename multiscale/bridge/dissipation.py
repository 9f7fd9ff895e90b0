"""Fits of the atomistic coefficient of restitution e(v_coll) (LJ units: v in sigma/tau, e dimensionless): two forms,
``thornton`` (Thornton, J. Appl. Mech. 64 (1997) 383) and ``plateau_power``, both an elastic plateau up to a yield
speed v_y and a decay beyond it, fitted to the per-speed means weighted by their standard errors; the form with the
lower Akaike information criterion is chosen. Runs whose energy error exceeds 2 % of K_cm are left out.

Background: ``docs/bridge.md``.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
from scipy.optimize import curve_fit

from ..atomistic.protocol import DEFAULT_MAX_BUDGET_ERROR
from ..errors import MultiscaleError, ParameterError, check_items
from ..plots import canvas, save

#: Runs are used when |energy error| <= this fraction of the initial centre-of-mass kinetic energy (the bound that
#: flags a collision unreliable).
MAX_BUDGET_ERROR = DEFAULT_MAX_BUDGET_ERROR
#: Weights of the fit: a speed with one seed gets this standard error; no standard error counts below the floor.
SINGLE_SEED_STDERR, STDERR_FLOOR = 0.02, 0.005


class FitError(MultiscaleError, ValueError):
    """The data cannot support the requested fit (missing or NaN values, too few speeds, no convergence)."""


def thornton(v, e0, v_y):
    """Thornton (1997) elastic-perfectly-plastic restitution, scaled by e0.

    Parameters
    ----------
    v : float or array_like
        Impact speeds, in sigma/tau for atomistic data (any unit, the same as ``v_y``).
    e0 : float
        Restitution on the elastic plateau (dimensionless).
    v_y : float
        Yield speed, in the unit of ``v``.

    Returns
    -------
    ndarray
        e(v) (dimensionless), shaped like ``v``.

    Notes
    -----
    With x = v_y/v: e = e0 for v <= v_y, else
    e0 sqrt(6 sqrt3 / 5) sqrt(1 - x^2/6) [x / (x + 2 sqrt(6/5 - x^2/5))]^(1/4) (Thornton, J. Appl. Mech. 64 (1997)
    383). Physically derived (onset of plasticity at a contact pressure limit), two parameters, decays as v^(-1/4).
    """
    v = np.asarray(v, dtype=float)
    x = np.clip(v_y / np.where(v > 0, v, np.inf), 0.0, 1.0)  # x = 1 on the elastic plateau (v <= v_y)
    shape = (math.sqrt(6 * math.sqrt(3) / 5) * np.sqrt(1 - x * x / 6)
             * (x / (x + 2 * np.sqrt(6 / 5 - x * x / 5))) ** 0.25)
    return e0 * np.where(v <= v_y, 1.0, shape)


def plateau_power(v, e0, v_y, p):
    """Plateau-power restitution e0 (1 + (v/v_y)^(2p))^(-1/2).

    Parameters
    ----------
    v : float or array_like
        Impact speeds, in sigma/tau for atomistic data (any unit, the same as ``v_y``).
    e0 : float
        Restitution on the plateau (dimensionless).
    v_y : float
        Yield speed, in the unit of ``v``.
    p : float
        Exponent of the asymptotic decay e ~ v^-p (dimensionless).

    Returns
    -------
    ndarray
        e(v) (dimensionless), shaped like ``v``.

    Notes
    -----
    The same plateau as :func:`thornton` and an asymptotic power law v^-p with a free exponent (Johnson's v^(-1/4)
    is p = 1/4). LJ nanoparticles soften by heating as they deform (the report's Figure 4), so their e falls faster
    than the fixed-exponent law.
    """
    v = np.asarray(v, dtype=float)
    return e0 / np.sqrt(1.0 + (v / v_y) ** (2 * p))


#: The fit forms: name -> (function of (v, *parameters), parameter names).
FORMS = {"thornton": (thornton, ("e0", "v_y")), "plateau_power": (plateau_power, ("e0", "v_y", "p"))}
#: Fewest different speeds a fit of e(v) needs: more than the parameters of the smallest form.
MIN_SPEEDS = min(len(names) for _, names in FORMS.values()) + 1


@dataclass
class DissipationFit:
    """One fitted form of e(v), callable: ``fit(v)`` is e at speeds v (sigma/tau).

    Attributes
    ----------
    form : str
        Key of :data:`FORMS`: ``"thornton"`` or ``"plateau_power"``.
    names : tuple of str
        Parameter names: ``("e0", "v_y")`` or ``("e0", "v_y", "p")``.
    values : list of float
        Fitted parameters: e0 (dimensionless), v_y (sigma/tau), p (dimensionless).
    covariance : list of list of float
        Covariance matrix of ``values`` (products of their units).
    speed_range : tuple of float
        (smallest, largest) fitted speed, in sigma/tau: where the fit is valid.
    residuals : list of float
        data - fit at each speed (dimensionless).
    chi2 : float
        Weighted chi^2 (dimensionless).
    aic : float
        Akaike information criterion chi^2 + 2 k, k the number of parameters.
    uncertainty_scale : float
        sqrt(max(1, chi^2 / (n - k))), the factor the parameter errors were inflated by (1: the fit is consistent
        with the seed-to-seed errors), dimensionless.
    speeds : list of float
        Fitted speeds, ascending, in sigma/tau.
    means : list of float
        Mean e at each speed (dimensionless).
    stderrs : list of float
        Standard error of the mean at each speed; NaN for a single seed.
    counts : list of int
        Runs used at each speed.
    uncertainties : list of float
        Standard errors of ``values``, sqrt of the covariance diagonal (property).
    """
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
    uncertainty_scale: float = 1.0

    def __call__(self, v):
        """e at speeds ``v`` (sigma/tau), dimensionless."""
        return FORMS[self.form][0](v, *self.values)

    @property
    def uncertainties(self) -> list:
        """Standard errors of ``values``, sqrt of the covariance diagonal (units of ``values``)."""
        return [math.sqrt(max(self.covariance[i][i], 0.0)) for i in range(len(self.values))]

    def to_dict(self) -> dict:
        """The fit as a plain dict.

        Returns
        -------
        dict
            Every field (:func:`dataclasses.asdict`), units as in the attributes.
        """
        return asdict(self)


def speed_table(runs: list[dict], key: str = "restitution"):
    """Per-speed statistics of the usable runs: speeds, mean e, standard error, count.

    Parameters
    ----------
    runs : list of dict
        Collision records with ``restitution`` (dimensionless), ``velocity`` (sigma/tau), ``energy_drift_abs`` and
        ``kinetic_cm_initial`` (both in epsilon) and optionally ``record`` (named in error messages).
    key : str
        Which restitution: ``"restitution"`` (energy budget) or ``"restitution_cm"`` (normal centre of mass).

    Returns
    -------
    speeds : list of float
        Distinct speeds with usable runs, ascending, in sigma/tau.
    means : list of float
        Mean e at each speed (dimensionless).
    stderrs : list of float
        Standard error of the mean (ddof=1) at each speed; NaN for a single run.
    counts : list of int
        Usable runs at each speed.

    Raises
    ------
    FitError
        A run has a missing or NaN restitution or velocity.

    Notes
    -----
    A run is usable when ``energy_drift_abs`` <= :data:`MAX_BUDGET_ERROR` x ``kinetic_cm_initial``. The result is
    independent of the order of ``runs`` to the last bit (each speed's values are summed in sorted order).
    """
    by_v: dict[float, list[float]] = {}
    for r in runs:
        e, v = r.get(key), r.get("velocity")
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


def fit_restitution(runs: list[dict], form: str | None = None,
                    key: str = "restitution") -> tuple[DissipationFit, list[DissipationFit]]:
    """Fit every form (or only ``form``) of e(v) to the per-speed means and choose one by AIC.

    Parameters
    ----------
    runs : list of dict
        Collision records, as :func:`speed_table` reads them (``velocity`` in sigma/tau).
    form : {"thornton", "plateau_power"}, optional
        Fit only this form; None: every form with fewer parameters than there are speeds.
    key : str
        The restitution fitted (:func:`speed_table`).

    Returns
    -------
    chosen : DissipationFit
        The fit with the lowest AIC.
    fits : list of DissipationFit
        Every fit made.

    Raises
    ------
    ParameterError
        ``form`` is not a key of :data:`FORMS`.
    FitError
        A run has a missing or NaN value, fewer than two usable speeds, too few speeds for the form(s), a fit did
        not converge, or every form's fit sits at a bound of its parameters (a form that does is never chosen).

    Notes
    -----
    Weighted by the standard errors of the means: a floor of :data:`STDERR_FLOOR` keeps a zero spread from
    dominating; a single seed counts :data:`SINGLE_SEED_STDERR`. scipy ``curve_fit`` with ``absolute_sigma``, bounds
    e0 in [0, 1.5], v_y in [1e-6 v_min, 1e3 v_max], p in [0.01, 20]. AIC = chi^2 + 2 k. Where chi^2 exceeds the
    degrees of freedom n - k, the covariance is multiplied by chi^2 / (n - k) (the Birge ratio squared; Birge, Phys.
    Rev. 40 (1932) 207; what ``curve_fit`` does without ``absolute_sigma``), so the parameter errors reflect the
    misfit; ``uncertainty_scale`` says by how much.
    """
    if form is not None and form not in FORMS:
        raise ParameterError("form", form, f"one of {', '.join(FORMS)}")
    runs = check_items("runs", runs, dict, "a list of run dicts (a sweep's runs, velocity and restitution each)")
    speeds, means, stderr, counts = speed_table(runs, key)
    if len(speeds) < 2:
        raise FitError(f"{len(speeds)} usable speed(s): a dissipation fit needs several speeds spanning the plateau "
                       "and the decay")
    sigma = np.array([s if math.isfinite(s) else SINGLE_SEED_STDERR for s in stderr])
    sigma = np.maximum(sigma, STDERR_FLOOR)
    v, e = np.array(speeds), np.array(means)
    fits, at_bounds = [], []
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
        if edge := _at_bound(names, popt, bounds):  # the data do not place it: not an estimate (issue 28)
            at_bounds.append(f"{name} ({edge})")
            continue
        resid = e - fn(v, *popt)
        chi2 = float(np.sum((resid / sigma) ** 2))
        dof = len(v) - len(names)
        scale = max(1.0, chi2 / dof) if dof > 0 else 1.0  # Birge ratio^2: errors that the scatter says are too small
        fits.append(DissipationFit(name, names, popt.tolist(), (pcov * scale).tolist(),
                                   (float(v.min()), float(v.max())), resid.tolist(), chi2, chi2 + 2 * len(names),
                                   speeds, means, stderr, counts, uncertainty_scale=float(np.sqrt(scale))))
    if not fits and at_bounds:
        raise FitError(f"every fit of e(v) over {len(speeds)} speeds sits at a bound of its parameters: "
                       f"{'; '.join(at_bounds)}; the speeds do not determine the form (add speeds across the "
                       f"plateau and the decay)")
    if not fits:
        raise FitError(f"{len(speeds)} speeds are too few for any form (the smallest has 2 parameters)")
    return min(fits, key=lambda f: f.aic), fits


def _at_bound(names, values, bounds) -> str | None:
    """'name = value at its lower/upper bound' for the first fitted parameter within 1e-6 x (hi - lo) of a bound of
    ``bounds`` (a value the optimiser stopped at, not one the data placed), else None."""
    for n, x, lo, hi in zip(names, values, bounds[0], bounds[1], strict=True):
        tol = 1e-6 * (hi - lo)
        if x - lo <= tol or hi - x <= tol:
            return f"{n} = {x:.6g} at its {'lower' if x - lo <= tol else 'upper'} bound"
    return None


def plot_fit(chosen: DissipationFit, fits: list[DissipationFit], path=None, dem: list[dict] | None = None,
             ax=None):
    """Plot the data (mean +- standard error) and every fitted form, the chosen one solid, against v_coll.

    Parameters
    ----------
    chosen : DissipationFit
        The chosen fit (drawn solid); its data and speed range (sigma/tau) are plotted.
    fits : list of DissipationFit
        Every fit (the others drawn dashed).
    path : str or os.PathLike, optional
        Where to save a PNG; None: not saved.
    dem : list of dict, optional
        The DEM contact's e at the same atomistic speeds (``restitution_check`` rows: ``velocity_atomistic``,
        ``e_dem``), drawn as red squares.
    ax : matplotlib.axes.Axes, optional
        Draw here (:func:`multiscale.plots.canvas`); default a new figure.

    Returns
    -------
    matplotlib.figure.Figure
        The figure (``ax.figure`` when given ``ax``): e against v_coll (sigma/tau, log axis).
    """
    v = np.geomspace(chosen.speed_range[0], chosen.speed_range[1], 200)
    fig, (ax,) = canvas(ax)
    ax.errorbar(chosen.speeds, chosen.means, yerr=np.nan_to_num(chosen.stderrs), fmt="ko", capsize=3,
                label="LJ collisions (mean +- s.e.)")
    for f in fits:
        ax.plot(v, f(v), "-" if f is chosen else "--", label=f"{f.form} (AIC {f.aic:.1f})")
    if dem:
        ax.plot([r["velocity_atomistic"] for r in dem], [r["e_dem"] for r in dem], "rs", mfc="none",
                label="DEM contact (LAMMPS two-sphere impacts)")
    ax.set_xscale("log")
    ax.set_xlabel(r"$v_{coll}$ [$\sigma/\tau$]")
    ax.set_ylabel("e")
    ax.set_ylim(0, 1.05)
    ax.legend(fontsize=8)
    save(fig, path)
    return fig


__all__ = ["MAX_BUDGET_ERROR", "SINGLE_SEED_STDERR", "STDERR_FLOOR", "FORMS", "MIN_SPEEDS", "FitError",
           "DissipationFit", "thornton", "plateau_power", "speed_table", "fit_restitution", "plot_fit"]
