"""JKR adhesive elastic contact, parametrised by the contact radius a (consistent units; gamma per surface).

With w = 2 gamma the work of adhesion, E* and R* the effective modulus and radius (:mod:`.effective`):

    F(a)     = 4 E* a^3 / (3 R*) - sqrt(8 pi w E* a^3)          (Johnson, Kendall & Roberts, Proc. R. Soc. A 324 (1971) 301)
    delta(a) = a^2 / R* - sqrt(2 pi w a / E*)                   (Johnson 1985, sec. 5.5; Johnson & Greenwood 1997)

This is exactly LAMMPS ``jkr``: F = k a^3/R - 2 pi a^2 sqrt(4 gamma E*/(pi a)), k = 4/3 E*. Positive overlap delta
is compression, positive force repulsion. Two detachment conventions exist:

* LAMMPS drops the contact at the load-controlled pull-off point a_c = a0 / 4^(1/3), where F = -F_c = -3 pi gamma R*
  and delta_c = -(3 pi^2 gamma^2 R* / (16 E*^2))^(1/3) (``gran_normal_jkr_pulloff_distance``);
* Thornton & Ning (Powder Technol. 99 (1998) 154) and Chokshi, Tielens & Hollenbach (ApJ 407 (1993) 806) let the
  contact live to the fixed-grip (displacement-controlled) instability d delta/da = 0, a_f = a0 / 6^(2/3), where
  F = -5/9 F_c and the neck snaps.

Both form the contact at delta = 0 (F jumps to -8/9 F_c). The energy lost in one elastic loading-unloading cycle is
the work to separate, the integral of -F over the tensile branch from delta = 0 down to the detachment overlap; it
sets the elastic sticking velocity V_s = sqrt(2 W / m*) and e = sqrt(1 - (V_s / v)^2) above it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import quad

from .effective import Contact


def _w(c: Contact) -> float:
    return 2.0 * c.gamma


def jkr_force(contact: Contact, a):
    """F(a) (force units) at contact radius a."""
    a = np.asarray(a, dtype=float)
    c = contact
    return 4.0 * c.modulus * a ** 3 / (3.0 * c.radius) - np.sqrt(8.0 * math.pi * _w(c) * c.modulus * a ** 3)


def jkr_overlap(contact: Contact, a):
    """delta(a) (length) at contact radius a."""
    a = np.asarray(a, dtype=float)
    c = contact
    return a ** 2 / c.radius - np.sqrt(2.0 * math.pi * _w(c) * a / c.modulus)


def jkr_contact_radius(contact: Contact, overlap):
    """a(delta): the real root of delta = a^2/R - sqrt(2 pi w a / E*) on the stable branch (a >= a_f), in closed form.

    With s = sqrt(a) the relation is the quartic s^4 - p s - q = 0 (p = R sqrt(2 pi w / E*), q = R delta), solved
    by Ferrari's method: the resolvent cubic m^3 + q m - p^2/8 = 0 (Cardano, its largest real root), then
    s = (sqrt(2m) + sqrt(-2m + 2p/sqrt(2m))) / 2. Below the fixed-grip overlap there is no contact: NaN there.
    """
    c = contact
    d = np.asarray(overlap, dtype=float)
    p = c.radius * math.sqrt(2.0 * math.pi * _w(c) / c.modulus)
    q = c.radius * d
    if p == 0.0:  # no adhesion: Hertz
        return np.sqrt(np.where(d >= 0, c.radius * d, np.nan))
    # depressed cubic m^3 + P m + Q = 0, P = q, Q = -p^2/8; three real roots when 4P^3 + 27Q^2 < 0
    P, Q = q.astype(complex), -p * p / 8.0
    disc = np.sqrt(Q * Q / 4.0 + P ** 3 / 27.0)
    u = (-Q / 2.0 + disc) ** (1.0 / 3.0)
    roots = []
    for k in range(3):
        uk = u * np.exp(2j * math.pi * k / 3.0)
        roots.append(uk - P / (3.0 * uk))
    m = np.max(np.real(np.stack(roots)), axis=0)
    root2m = np.sqrt(2.0 * m)
    inner = -2.0 * m + 2.0 * p / root2m  # zero at the fixed-grip point (double root); round-off may dip below
    a = (0.5 * (root2m + np.sqrt(np.maximum(inner, 0.0)))) ** 2
    d_f = thornton_ning_detach(c).overlap
    return np.where(d >= d_f * (1.0 + 1e-12), a, np.nan)


def jkr_force_at_overlap(contact: Contact, overlap):
    """F(delta) on the JKR curve (NaN where no JKR contact can exist)."""
    return jkr_force(contact, jkr_contact_radius(contact, overlap))


@dataclass(frozen=True)
class ContactPoint:
    """A point of the JKR curve: contact radius, overlap and force (consistent units)."""
    contact_radius: float
    overlap: float
    force: float


def jkr_equilibrium(contact: Contact) -> ContactPoint:
    """Zero-load point: a0 = (9 pi w R*^2 / (2 E*))^(1/3), delta0 = a0^2 / (3 R*) (JKR 1971; Johnson 1985, sec. 5.5)."""
    c = contact
    a0 = (9.0 * math.pi * _w(c) * c.radius ** 2 / (2.0 * c.modulus)) ** (1.0 / 3.0)
    return ContactPoint(a0, a0 ** 2 / (3.0 * c.radius), 0.0)


def jkr_pulloff_force(contact: Contact) -> float:
    """F_c = 3/2 pi w R* = 3 pi gamma R* (JKR 1971): the largest tensile force (a positive number)."""
    return 1.5 * math.pi * _w(contact) * contact.radius


def lammps_detach(contact: Contact) -> ContactPoint:
    """Where LAMMPS ``jkr`` drops the contact: a_c = a0 / 4^(1/3), F = -F_c,
    delta_c = -(3 pi^2 gamma^2 R* / (16 E*^2))^(1/3)."""
    a = jkr_equilibrium(contact).contact_radius / 4.0 ** (1.0 / 3.0)
    return ContactPoint(a, float(jkr_overlap(contact, a)), float(jkr_force(contact, a)))


def thornton_ning_detach(contact: Contact) -> ContactPoint:
    """Fixed-grip instability of Thornton & Ning 1998 (and Chokshi et al. 1993): a_f = a0 / 6^(2/3), F = -5/9 F_c,
    delta_f = 3^(2/3) delta_c (twice as far into tension as LAMMPS's detachment, to 0.1 %)."""
    a = jkr_equilibrium(contact).contact_radius / 6.0 ** (2.0 / 3.0)
    return ContactPoint(a, float(jkr_overlap(contact, a)), float(jkr_force(contact, a)))


def _contact_at_zero_overlap(contact: Contact) -> float:
    """a where delta = 0: a^3 = 2 pi w R*^2 / E*."""
    return (2.0 * math.pi * _w(contact) * contact.radius ** 2 / contact.modulus) ** (1.0 / 3.0)


def work_to_separate(contact: Contact, convention: str = "lammps") -> float:
    """Energy lost in one elastic approach-separation cycle: W = integral of -F d delta from the detachment
    overlap up to delta = 0 (scipy ``quad`` over a, d delta = delta'(a) da). ``convention``: ``"lammps"``
    (detach at F = -F_c) or ``"thornton_ning"`` (detach at the fixed-grip instability)."""
    end = {"lammps": lammps_detach, "thornton_ning": thornton_ning_detach}
    if convention not in end:
        raise ValueError(f"convention={convention!r} is not allowed: use 'lammps' or 'thornton_ning'")
    c = contact
    if c.gamma == 0.0:
        return 0.0

    def integrand(a):
        d_delta = 2.0 * a / c.radius - 0.5 * math.sqrt(2.0 * math.pi * _w(c) / (c.modulus * a))
        return -float(jkr_force(c, a)) * d_delta

    value, _ = quad(integrand, end[convention](c).contact_radius, _contact_at_zero_overlap(c), epsabs=0.0,
                    epsrel=1e-12, limit=200)
    return value


def sticking_velocity(contact: Contact, convention: str = "lammps") -> float:
    """Elastic sticking velocity V_s = sqrt(2 W / m*) (relative speed; the energy balance of Thornton & Ning 1998).

    ``"lammps"`` is what a LAMMPS ``jkr`` simulation shows; ``"thornton_ning"`` the full-JKR value of the literature
    (larger: the LAMMPS value is 0.70 of it, for any material).
    """
    return math.sqrt(2.0 * work_to_separate(contact, convention) / contact.mass)


def restitution_elastic(contact: Contact, speed, convention: str = "lammps"):
    """e = sqrt(1 - (V_s / v)^2) above V_s, 0 (stick) below, for an undamped JKR impact at relative speed v."""
    v = np.asarray(speed, dtype=float)
    vs = sticking_velocity(contact, convention)
    return np.sqrt(np.where(v > vs, 1.0 - (vs / np.where(v > 0, v, 1.0)) ** 2, 0.0))
