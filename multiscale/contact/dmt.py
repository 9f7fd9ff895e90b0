"""DMT adhesive contact as LAMMPS ``dmt`` models it (consistent units; gamma per surface, w = 2 gamma).

F(delta) = 4/3 E* R*^(1/2) delta^(3/2) - 2 pi w R* for delta > 0 (Derjaguin, Muller & Toporov, J. Colloid Interface
Sci. 53 (1975) 314: Hertz plus a constant adhesive force; Maugis, *Contact, Adhesion and Rupture of Elastic
Solids*, 2000, ch. 5). The contact exists only at positive overlap, so the adhesive force appears and
vanishes at delta = 0 along the same path: an undamped LAMMPS DMT impact loses no energy and never sticks.
"""
from __future__ import annotations

import math

import numpy as np

from .effective import Contact
from .hertz import hertz_force


def dmt_pulloff_force(contact: Contact) -> float:
    """F_c = 2 pi w R* = 4 pi gamma R* (DMT 1975)."""
    return 4.0 * math.pi * contact.gamma * contact.radius


def dmt_force(contact: Contact, overlap):
    """F(delta) (force units): Hertz minus F_c for delta > 0, zero otherwise."""
    d = np.asarray(overlap, dtype=float)
    return np.where(d > 0, hertz_force(contact, d) - dmt_pulloff_force(contact), 0.0)


def dmt_equilibrium_overlap(contact: Contact) -> float:
    """delta0 with F = 0: 4/3 E* R*^(1/2) delta0^(3/2) = 4 pi gamma R*, delta0 = (3 pi gamma R*^(1/2) / E*)^(2/3)."""
    return (3.0 * math.pi * contact.gamma * math.sqrt(contact.radius) / contact.modulus) ** (2.0 / 3.0)
