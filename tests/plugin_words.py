"""The plugin's grammar rendered from keyword arguments, for the plugin's own tests: raw words, bad ones included,
without the contact-law registry (the package renders a law's words in one place,
:class:`multiscale.laws.ContactModel`). DEM reduced units."""
from numbers import Real

from multiscale.errors import ParameterError, check_int, check_real
from multiscale.lammps import number
from multiscale.plugin import STYLE


def _numbers(name: str, values, lo: float, lo_open: bool) -> list[float]:
    if isinstance(values, (str, bytes, Real)) or not hasattr(values, "__iter__"):
        raise ParameterError(name, values, "a sequence of numbers")
    return [check_real(f"{name}[{i}]", x, lo, None, lo_open=lo_open) for i, x in enumerate(values)]


def _sds(name: str, values) -> str:
    if isinstance(values, (str, bytes, Real)) or not hasattr(values, "__iter__") or len(values) != 3:
        raise ParameterError(name, values, "three numbers (k > 0, gamma >= 0, mu >= 0)")
    k, g, mu = values
    k = check_real(f"{name}.k", k, 0.0, None, lo_open=True)
    g = check_real(f"{name}.gamma", g, 0.0, None)
    mu = check_real(f"{name}.mu", mu, 0.0, None)
    return f"sds {number(k)} {number(g)} {number(mu)}"


def _damping_words(table, eta0: float, eta) -> str:
    if table is None:
        return "damping viscoelastic"
    if isinstance(table, (str, bytes)) or not hasattr(table, "__len__") or len(table) != 2:
        raise ParameterError("table", table, "a pair (speeds, etas)")
    v = _numbers("speeds", table[0], 0.0, True)
    etas = _numbers("etas", table[1], 0.0, False)
    if not v:
        raise ParameterError("speeds", table[0], "at least one speed > 0")
    if any(b <= a for a, b in zip(v, v[1:], strict=False)):
        raise ParameterError("speeds", table[0], "strictly increasing speeds > 0")
    if len(etas) != len(v):
        raise ParameterError("etas", table[1], f"one eta >= 0 per speed ({len(v)} speeds)")
    if eta0 != 0.0:
        raise ParameterError("eta", eta, "0 with a table (the table gives each contact its eta)")
    pairs = " ".join(f"{number(a)} {number(b)}" for a, b in zip(v, etas, strict=True))
    return f"damping viscoelastic/table {len(v)} {pairs}"


def law_words(youngs_modulus: float, poisson: float, surface_energy: float | None = None, *, eta: float = 0.0,
              table=None, tangential: str = "linear_nohistory", k_t: float | None = None, x_gamma_t: float = 0.0,
              mu_s: float = 0.0, rolling=None, twisting=None, detach: str = "lammps") -> str:
    """The law words of ``pair_coeff * *`` (pair style ``msgran``) and of ``fix ... msgran/wall granular``, values
    checked first; the grammar of LAMMPS's ``pair_style granular`` (see ``src/ms_law.cpp``).

    Parameters
    ----------
    youngs_modulus : float
        Young's modulus E > 0 of the spheres, in the engine's pressure units (m g/d^2 in DEM reduced units).
    poisson : float
        Poisson ratio nu in (-1, 0.5], dimensionless.
    surface_energy : float or None, optional
        Surface energy gamma > 0 per surface (work of adhesion 2 gamma), energy per area (m g/d): ``jkr``;
        None: ``hertz/material`` (no adhesion).
    eta : float, optional
        Viscoelastic damping coefficient eta_n0 >= 0 of every contact, 1/(d sqrt(d/g)) (``damping viscoelastic``);
        must be 0 with a table.
    table : tuple of (speeds, etas) or None, optional
        ``damping viscoelastic/table``: closing speeds v_i > 0, strictly increasing, in d/sqrt(d/g), and the eta_i
        >= 0 each contact takes at first touch (linear in ln v between entries, held at the ends).
    tangential : {"linear_nohistory", "mindlin"}, optional
        Tangential model; ``mindlin`` keeps the tangential displacement.
    k_t : float or None, optional
        Mindlin stiffness k_t > 0 (force/area); None: NULL, k_t = 8 G* from E and nu. Only with mindlin.
    x_gamma_t : float, optional
        Tangential damping as a fraction >= 0 of the normal damping prefactor.
    mu_s : float, optional
        Sliding friction coefficient >= 0.
    rolling, twisting : (k, gamma, mu) or None, optional
        SDS rolling / twisting resistance: stiffness k > 0, damping gamma >= 0, friction mu >= 0.
    detach : {"lammps", "fixed_grip"}, optional
        When a JKR contact breaks: at overlap -delta_c (LAMMPS) or at the end of the displacement-controlled
        stable branch, overlap -3^(2/3) delta_c (``fixed_grip``, jkr only).

    Returns
    -------
    str
        e.g. ``"jkr E eta nu gamma damping viscoelastic tangential linear_nohistory 0 0"``.

    Raises
    ------
    ParameterError
        A value out of its range (named with its allowed range), an unknown model, speeds not strictly
        increasing, a table with another number of etas than speeds, or eta != 0 with a table.
    """
    e = check_real("youngs_modulus", youngs_modulus, 0.0, None, lo_open=True)
    nu = check_real("poisson", poisson, -1.0, 0.5, lo_open=True)
    eta0 = check_real("eta", eta, 0.0, None)
    if surface_energy is None:
        words = [f"hertz/material {number(e)} {number(eta0)} {number(nu)}"]
    else:
        gamma = check_real("surface_energy", surface_energy, 0.0, None, lo_open=True)
        words = [f"jkr {number(e)} {number(eta0)} {number(nu)} {number(gamma)}"]
    words.append(_damping_words(table, eta0, eta))
    xt = check_real("x_gamma_t", x_gamma_t, 0.0, None)
    mu = check_real("mu_s", mu_s, 0.0, None)
    if tangential == "linear_nohistory":
        if k_t is not None:
            raise ParameterError("k_t", k_t, "None with tangential linear_nohistory")
        words.append(f"tangential linear_nohistory {number(xt)} {number(mu)}")
    elif tangential == "mindlin":
        kt = "NULL" if k_t is None else number(check_real("k_t", k_t, 0.0, None, lo_open=True))
        words.append(f"tangential mindlin {kt} {number(xt)} {number(mu)}")
    else:
        raise ParameterError("tangential", tangential, "'linear_nohistory' or 'mindlin'")
    if rolling is not None:
        words.append("rolling " + _sds("rolling", rolling))
    if twisting is not None:
        words.append("twisting " + _sds("twisting", twisting))
    if detach not in ("lammps", "fixed_grip"):
        raise ParameterError("detach", detach, "'lammps' or 'fixed_grip'")
    if detach == "fixed_grip" and surface_energy is None:
        raise ParameterError("detach", detach, "'lammps' without adhesion (fixed_grip needs jkr)")
    if detach != "lammps":
        words.append(f"detach {detach}")
    return " ".join(words)


def msgran_commands(words: str, slots: int | None = None) -> list[str]:
    """LAMMPS commands for pair style ``msgran`` (after :func:`load_plugin`).

    Parameters
    ----------
    words : str
        The law words, as :func:`law_words` gives them (the same words ``pair_style granular`` takes).
    slots : int or None, optional
        Contacts one sphere may hold at once, 1 to 4096; None keeps the style's default, 16.

    Returns
    -------
    list of str
        ``pair_style msgran [K]``, ``pair_coeff * * <words>`` and ``comm_modify vel yes``.

    Raises
    ------
    ParameterError
        ``words`` is not a non-empty string, or ``slots`` is out of range.
    """
    if not isinstance(words, str) or not words.strip():
        raise ParameterError("words", words, "the law words (a non-empty string, see law_words)")
    style = f"pair_style {STYLE}" if slots is None else f"pair_style {STYLE} {check_int('slots', slots, 1, 4096)}"
    return [style, f"pair_coeff * * {words.strip()}", "comm_modify vel yes"]
