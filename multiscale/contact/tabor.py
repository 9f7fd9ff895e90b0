"""Tabor parameter and the adhesion model it recommends (consistent units)."""
from __future__ import annotations

from ..errors import check_real
from .effective import Contact

#: Adhesion-map limits of Johnson & Greenwood (J. Colloid Interface Sci. 192 (1997) 326, Fig. 1): DMT below 0.1,
#: JKR above 5, the Maugis transition in between.
DMT_BELOW, JKR_ABOVE = 0.1, 5.0


def tabor_parameter(contact: Contact, equilibrium_separation: float) -> float:
    """mu = (R* w^2 / (E*^2 z0^3))^(1/3) with w = 2 gamma (Tabor, J. Colloid Interface Sci. 58 (1977) 2;
    Johnson & Greenwood 1997). ``equilibrium_separation`` z0 (length): the atomic equilibrium spacing,
    about 0.3-0.4 nm for van der Waals solids."""
    z0 = check_real("equilibrium_separation", equilibrium_separation, 0.0, None, lo_open=True)
    w = 2.0 * contact.gamma
    return (contact.radius * w ** 2 / (contact.modulus ** 2 * z0 ** 3)) ** (1.0 / 3.0)


def recommended_model(tabor: float) -> str:
    """``"dmt"`` for mu < 0.1, ``"jkr"`` for mu > 5, ``"transition"`` in between (Johnson & Greenwood 1997)."""
    mu = check_real("tabor", tabor, 0.0, None)
    return "dmt" if mu < DMT_BELOW else "jkr" if mu > JKR_ABOVE else "transition"
