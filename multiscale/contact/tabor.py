"""Tabor parameter and the adhesion model (DMT, JKR or the Maugis transition) it recommends.

Consistent units, except :data:`DEFAULT_EQUILIBRIUM_SEPARATION`, which is in metres. Background: ``docs/contact.md``.
"""
from __future__ import annotations

from ..errors import check_real
from .effective import Contact

#: Adhesion-map limits of Johnson & Greenwood (J. Colloid Interface Sci. 192 (1997) 326, Fig. 1): DMT below 0.1,
#: JKR above 5, the Maugis transition in between.
DMT_BELOW, JKR_ABOVE = 0.1, 5.0
#: Atomic equilibrium spacing z0 of van der Waals solids used when none is given, m (0.3-0.4 nm).
DEFAULT_EQUILIBRIUM_SEPARATION = 0.4e-9


def tabor_parameter(contact: Contact, equilibrium_separation: float) -> float:
    """Tabor parameter mu of a contact.

    Parameters
    ----------
    contact : Contact
        Effective properties (E*, R*, gamma) of the contact; consistent units.
    equilibrium_separation : float
        Atomic equilibrium spacing z0, > 0, about 0.3-0.4 nm for van der Waals solids; length, in the same consistent
        units as ``contact``.

    Returns
    -------
    float
        mu; dimensionless.

    Raises
    ------
    multiscale.errors.ParameterError
        If ``equilibrium_separation`` is not a finite positive number.

    Notes
    -----
    mu = (R* w^2 / (E*^2 z0^3))^(1/3) with w = 2 gamma (Tabor, J. Colloid Interface Sci. 58 (1977) 2;
    Johnson & Greenwood 1997).
    """
    z0 = check_real("equilibrium_separation", equilibrium_separation, 0.0, None, lo_open=True)
    w = 2.0 * contact.gamma
    return (contact.radius * w ** 2 / (contact.modulus ** 2 * z0 ** 3)) ** (1.0 / 3.0)


def recommended_model(tabor: float) -> str:
    """Adhesion model the Tabor parameter recommends.

    Parameters
    ----------
    tabor : float
        Tabor parameter mu, >= 0; dimensionless.

    Returns
    -------
    str
        ``"dmt"`` for mu < 0.1, ``"jkr"`` for mu > 5, ``"transition"`` in between (Johnson & Greenwood 1997).

    Raises
    ------
    multiscale.errors.ParameterError
        If ``tabor`` is not a finite number >= 0.
    """
    mu = check_real("tabor", tabor, 0.0, None)
    return "dmt" if mu < DMT_BELOW else "jkr" if mu > JKR_ABOVE else "transition"


__all__ = ["DMT_BELOW", "JKR_ABOVE", "DEFAULT_EQUILIBRIUM_SEPARATION", "tabor_parameter", "recommended_model"]
