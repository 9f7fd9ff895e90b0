"""Fractal aggregates of identical spheres: tuned particle-cluster (``pca``) and cluster-cluster (``cca``)
aggregation after Filippov, Zurita & Rosner (J. Colloid Interface Sci. 229 (2000) 261) and FracVAL (Moran et al.,
Comput. Phys. Commun. 239 (2019) 225), and untuned ballistic cluster-cluster aggregation (``bcca``). Every tuned
merge obeys the fractal law N = kf (Rg/a)^Df exactly. Lengths are in the caller's length unit (d = 1 in DEM, where
the sphere radius is a = 0.5).

Background: ``docs/aggregates.md``.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import ase.io
import numpy as np
from ase import Atoms
from scipy.spatial import cKDTree
from scipy.spatial.transform import Rotation

from ..errors import MultiscaleError, ParameterError, check_int, check_path, check_real
from .timestep import MAX_OVERLAP_FRACTION

#: Aggregation methods :func:`generate` accepts.
METHODS = ("pca", "cca", "bcca")
#: Default aggregates: the report's Df ~ 2.05 with kf = 1.3 (within the 1.2-1.8 that tuned aggregation reaches),
#: grown one sphere at a time.
DEFAULT_FRACTAL_DIMENSION, DEFAULT_PREFACTOR, DEFAULT_METHOD = 2.05, 1.3, "pca"
#: Merges making at most this many spheres may be untuned random contacts (a dimer has Rg = contact/2).
UNTUNED_BELOW = 8
#: Sphere radius of DEM aggregates (d = 1); cca's pca subclusters; placement attempts per merge.
SPHERE_RADIUS, DEFAULT_SUBCLUSTER, DEFAULT_ATTEMPTS = 0.5, 16, 2000
#: Most spheres in one aggregate.
MAX_SPHERES = 10_000_000
#: Largest random seed accepted (numpy's generators take any non-negative integer; this keeps seeds 64-bit).
MAX_SEED = 2 ** 63 - 1
#: Overlap tolerance, relative: no pair of spheres closer than contact x (1 - OVERLAP_TOL).
OVERLAP_TOL = 1e-9


class AggregationError(MultiscaleError, RuntimeError):
    """The requested aggregate could not be built within the bounded number of attempts.

    Raised by :func:`generate` when a tuned merge cannot reach the requested (Df, kf), or when an untuned or
    ballistic join finds no place without overlap.
    """


@dataclass
class _Cluster:
    x: np.ndarray  # positions relative to the centre of mass

    @property
    def n(self) -> int:
        return len(self.x)

    @property
    def rg2(self) -> float:
        return float(np.einsum("ij,ij->", self.x, self.x)) / len(self.x)


def fractal_rg(n: int, df: float, kf: float, a: float) -> float:
    """Radius of gyration that the fractal law N = kf (Rg/a)^Df asks for ``n`` spheres.

    Parameters
    ----------
    n : int
        Number of spheres N (dimensionless).
    df : float
        Fractal dimension Df (dimensionless).
    kf : float
        Fractal prefactor kf (dimensionless).
    a : float
        Sphere radius, in the caller's length unit (d = 1 in DEM).

    Returns
    -------
    float
        Point-mass radius of gyration Rg = a (N / kf)^(1/Df), in the unit of ``a``.
    """
    return a * (n / kf) ** (1.0 / df)


def _unit(v: np.ndarray) -> np.ndarray:
    return v / math.sqrt(float(v @ v))


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (numpy.cross is ~20x slower on single vectors)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _perpendicular_basis(e: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(e[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = _unit(_cross(e, helper))
    return u, _cross(e, u)


def _circle_point(center_a, ra, center_b, rb, rng):
    """A random point on the intersection circle of spheres S(A, ra) and S(B, rb), or None if they do not meet."""
    ab = center_b - center_a
    dist = math.sqrt(float(ab @ ab))
    if dist == 0.0:
        return None
    t = (dist * dist + ra * ra - rb * rb) / (2.0 * dist)
    h2 = ra * ra - t * t
    if h2 < -1e-12 * ra * ra:
        return None
    h = math.sqrt(max(h2, 0.0))
    e = ab / dist
    u, v = _perpendicular_basis(e)
    phi = rng.uniform(0.0, 2.0 * math.pi)
    return center_a + t * e + h * (math.cos(phi) * u + math.sin(phi) * v)


def _min_distance(a: np.ndarray, b: np.ndarray, tree: cKDTree | None) -> float:
    if tree is not None:
        d, _ = tree.query(b, k=1)
        return float(np.min(d))
    if len(b) == 1:
        diff = a - b[0]
        return math.sqrt(float(np.min(np.einsum("ij,ij->i", diff, diff))))
    if len(a) * len(b) > 4_000_000:
        return float(np.min(cKDTree(a).query(b, k=1)[0]))
    diff = a[:, None, :] - b[None, :, :]
    return float(np.sqrt(np.min(np.einsum("ijk,ijk->ij", diff, diff))))


def _place(c1: _Cluster, c2: _Cluster, gamma: float, contact: float, rng, attempts: int) -> np.ndarray | None:
    """Positions of c2 (in c1's frame) with its COM at distance ``gamma`` from c1's COM and one sphere of each at
    exactly ``contact``, nothing closer; None if not found in ``attempts`` tries."""
    r1 = np.sqrt(np.einsum("ij,ij->i", c1.x, c1.x))
    rho2 = np.sqrt(np.einsum("ij,ij->i", c2.x, c2.x))
    tree = cKDTree(c1.x) if c1.n * c2.n > 200_000 else None
    limit = contact * (1.0 - OVERLAP_TOL)
    # feasible pairs: |Gamma - r_i| <= rho_j + contact and Gamma + r_i >= |rho_j - contact|, i.e. r_i in [lo_j, hi_j]
    order = np.argsort(r1)
    r_sorted = r1[order]
    lower = np.maximum(gamma - rho2 - contact, np.abs(rho2 - contact) - gamma)
    upper = gamma + rho2 + contact
    first = np.searchsorted(r_sorted, lower, side="left")
    count = np.searchsorted(r_sorted, upper, side="right") - first
    total = int(count.sum())
    if total == 0:
        return None
    cumulative = np.cumsum(count)
    for _ in range(attempts):
        k = int(rng.integers(total))
        j = int(np.searchsorted(cumulative, k, side="right"))
        i = int(order[first[j] + k - (cumulative[j] - count[j])])
        rho = rho2[j]
        lo_j, hi_j = abs(rho - contact), rho + contact
        lo, hi = max(abs(gamma - r1[i]), lo_j), min(gamma + r1[i], hi_j)
        if lo > hi:
            continue
        length = rng.uniform(lo, hi) if hi > lo else lo
        p = _circle_point(np.zeros(3), gamma, c1.x[i], length, rng)
        if p is None:
            continue
        if rho == 0.0:
            x_contact = p
        else:
            x_contact = _circle_point(p, rho, c1.x[i], contact, rng)
            if x_contact is None:
                continue
        if c2.n == 1:
            placed = p[None, :]
        else:
            target = _unit(x_contact - p)
            align, _ = Rotation.align_vectors([target], [c2.x[j] / rho])
            spin = Rotation.from_rotvec(target * rng.uniform(0.0, 2.0 * math.pi))
            placed = p + (spin * align).apply(c2.x)
        if _min_distance(c1.x, placed, tree) >= limit:
            return placed
    return None


def _random_contact(c1: _Cluster, c2: _Cluster, contact: float, rng, attempts: int) -> np.ndarray | None:
    """Untuned join: c2 randomly oriented, touching c1 at ``contact`` at a random feasible place."""
    for _ in range(attempts):
        i, j = int(rng.integers(c1.n)), int(rng.integers(c2.n))
        q = Rotation.random(random_state=rng).apply(c2.x) if c2.n > 1 else c2.x
        direction = _unit(rng.normal(size=3))
        placed = q - q[j] + c1.x[i] + contact * direction
        if _min_distance(c1.x, placed, None) >= contact * (1.0 - OVERLAP_TOL):
            return placed
    return None


def _merge_tuned(c1: _Cluster, c2: _Cluster, df, kf, a, contact, rng, attempts, untuned_below) -> tuple[_Cluster, bool]:
    n = c1.n + c2.n
    gamma2 = (n * n * fractal_rg(n, df, kf, a) ** 2 / (c1.n * c2.n) - n * c1.rg2 / c2.n - n * c2.rg2 / c1.n)
    placed = None
    if gamma2 > 0:
        placed = _place(c1, c2, math.sqrt(gamma2), contact, rng, attempts)
    tuned = placed is not None
    if placed is None:
        if n > untuned_below:
            raise AggregationError(
                f"cannot join clusters of {c1.n} and {c2.n} spheres to Df={df:g}, kf={kf:g} "
                f"(Gamma^2 = {gamma2:.4g} a^2 needed) in {attempts} attempts: this (Df, kf) is not reachable by "
                f"tuned aggregation here; change kf (typically 1.2-1.8) or Df")
        placed = _random_contact(c1, c2, contact, rng, attempts)
        if placed is None:
            raise AggregationError(f"could not place a cluster of {c2.n} in contact with one of {c1.n}")
    x = np.vstack([c1.x, placed])
    return _Cluster(x - x.mean(axis=0)), tuned


def _grow_pca(count: int, df, kf, a, contact, rng, attempts, untuned_below, growth) -> tuple[_Cluster, int]:
    """Tuned particle-cluster growth to ``count`` spheres: the merge of :func:`_merge_tuned` with N2 = 1,
    Gamma^2 = N^2 Rg_N^2 / (N - 1) - N Rg_{N-1}^2, written for speed (preallocated positions, centre of mass and
    Rg^2 updated by the parallel-axis theorem, no sorting). Returns the cluster and its number of untuned steps."""
    x = np.zeros((count, 3))
    com = np.zeros(3)
    rg2 = 0.0
    limit2 = (contact * (1.0 - OVERLAP_TOL)) ** 2
    untuned = 0
    for n in range(1, count):
        big = n + 1
        gamma2 = big * big * fractal_rg(big, df, kf, a) ** 2 / n - big * rg2
        rel = x[:n] - com
        placed = None
        if gamma2 > 0:
            gamma = math.sqrt(gamma2)
            r = np.sqrt(np.einsum("ij,ij->i", rel, rel))
            candidates = np.nonzero(np.abs(r - gamma) <= contact)[0]
            for _ in range(attempts if candidates.size else 0):
                i = int(candidates[rng.integers(candidates.size)])
                p = _circle_point(np.zeros(3), gamma, rel[i], contact, rng)
                if p is None:
                    continue
                d = rel - p
                if float(np.min(np.einsum("ij,ij->i", d, d))) >= limit2:
                    placed = p + com
                    break
        if placed is None:
            if big > untuned_below:
                raise AggregationError(
                    f"cannot add sphere {big} to Df={df:g}, kf={kf:g} (Gamma^2 = {gamma2:.4g} a^2 needed) in "
                    f"{attempts} attempts: this (Df, kf) is not reachable by tuned aggregation here; change kf "
                    f"(typically 1.2-1.8) or Df")
            for _ in range(attempts):
                p = x[int(rng.integers(n))] + contact * _unit(rng.normal(size=3))
                d = x[:n] - p
                if float(np.min(np.einsum("ij,ij->i", d, d))) >= limit2:
                    placed = p
                    break
            if placed is None:
                raise AggregationError(f"could not place sphere {big} in contact with the cluster")
            untuned += 1
        x[n] = placed
        shift = placed - com
        rg2 = (n * rg2 + n / big * float(shift @ shift)) / big
        com = com + shift / big
        growth.append((big, math.sqrt(rg2)))
    return _Cluster(x - x.mean(axis=0)), untuned


def _merge_ballistic(c1: _Cluster, c2: _Cluster, a, contact, rng, attempts) -> _Cluster:
    """c2 randomly oriented, shot along a random straight line with a random impact parameter; it stops at first
    contact (Meakin 1984; Jullien & Botet 1987). Returns the joined cluster."""
    r1max = float(np.max(np.linalg.norm(c1.x, axis=1))) + a
    for _ in range(attempts):
        q = Rotation.random(random_state=rng).apply(c2.x) if c2.n > 1 else c2.x.copy()
        r2max = float(np.max(np.linalg.norm(q, axis=1))) + a
        u = _unit(rng.normal(size=3))
        e1, e2 = _perpendicular_basis(u)
        b = (r1max + r2max) * math.sqrt(rng.random())
        phi = rng.uniform(0, 2 * math.pi)
        offset = b * (math.cos(phi) * e1 + math.sin(phi) * e2)
        start = q + offset - (r1max + r2max + contact) * u  # entirely behind c1 along u
        # pairs whose paths come within the contact distance: perpendicular distance < contact
        p1 = np.stack([c1.x @ e1, c1.x @ e2], axis=1)
        p2 = np.stack([start @ e1, start @ e2], axis=1)
        hits = cKDTree(p1).query_ball_point(p2, contact)
        best = math.inf
        s1, s2 = c1.x @ u, start @ u
        for jj, ii in enumerate(hits):
            if not ii:
                continue
            ii = np.asarray(ii)
            perp2 = np.sum((p1[ii] - p2[jj]) ** 2, axis=1)
            t = s1[ii] - s2[jj] - np.sqrt(np.maximum(contact * contact - perp2, 0.0))
            t = t[t >= 0]
            if t.size:
                best = min(best, float(t.min()))
        if math.isfinite(best):
            x = np.vstack([c1.x, start + best * u])
            return _Cluster(x - x.mean(axis=0))
    raise AggregationError(f"ballistic join of clusters of {c1.n} and {c2.n} missed {attempts} times")


def _grow_cca(n: int, subcluster: int, df, kf, a, contact, rng, attempts: int, growth: list) -> tuple[_Cluster, int]:
    """Tuned cluster-cluster aggregation: tuned pca subclusters of ``subcluster`` spheres joined pairwise,
    smallest first, hierarchically; returns the cluster and its number of untuned merges."""
    sizes = [subcluster] * (n // subcluster) + ([n % subcluster] if n % subcluster else [])
    untuned, clusters = 0, []
    for size in sizes:
        c, k = _grow_pca(size, df, kf, a, contact, rng, attempts, UNTUNED_BELOW, growth)
        clusters.append(c)
        untuned += k
    while len(clusters) > 1:
        clusters.sort(key=lambda c: c.n)
        merged = []
        for k in range(0, len(clusters) - 1, 2):
            c, ok = _merge_tuned(clusters[k + 1], clusters[k], df, kf, a, contact, rng, attempts, UNTUNED_BELOW)
            untuned += not ok
            growth.append((c.n, math.sqrt(c.rg2)))
            merged.append(c)
        if len(clusters) % 2:
            merged.append(clusters[-1])
        clusters = merged
    return clusters[0], untuned


def _grow_bcca(n: int, a: float, contact: float, rng, attempts: int, growth: list) -> _Cluster:
    """Untuned ballistic cluster-cluster aggregation of ``n`` monomers, pairwise (shuffled, smallest first)."""
    clusters = [_Cluster(np.zeros((1, 3))) for _ in range(n)]
    while len(clusters) > 1:
        rng.shuffle(clusters)
        clusters.sort(key=lambda c: c.n)
        merged = [_merge_ballistic(clusters[k + 1], clusters[k], a, contact, rng, attempts)
                  for k in range(0, len(clusters) - 1, 2)]
        growth.extend((c.n, math.sqrt(c.rg2)) for c in merged)
        if len(clusters) % 2:
            merged.append(clusters[-1])
        clusters = merged
    return clusters[0]


def _as_atoms(cluster: _Cluster, a: float, growth: list, **info) -> Atoms:
    """The cluster as Atoms: spheres of radius ``a`` in ``arrays['radius']``, the request in ``info``, and the
    growth history (size, Rg) in ``info['growth']`` (kept in memory only: see :func:`write_aggregate`)."""
    atoms = Atoms(f"X{cluster.n}", positions=cluster.x)
    atoms.set_array("radius", np.full(cluster.n, a))
    atoms.info.update(info)
    atoms.info["growth"] = np.array(growth).reshape(-1, 2)
    return atoms


def generate(n: int, fractal_dimension: float = DEFAULT_FRACTAL_DIMENSION, prefactor: float = DEFAULT_PREFACTOR,
             method: str = DEFAULT_METHOD,
             seed: int | None = None, overlap: float = 0.0, radius: float = SPHERE_RADIUS,
             subcluster: int = DEFAULT_SUBCLUSTER, attempts: int = DEFAULT_ATTEMPTS) -> Atoms:
    """An aggregate of ``n`` spheres of radius ``radius`` as :class:`ase.Atoms`, centred on its centre of mass.

    Parameters
    ----------
    n : int
        Number of spheres, 1 to 10^7 (dimensionless).
    fractal_dimension : float, default :data:`DEFAULT_FRACTAL_DIMENSION` (2.05)
        Target fractal dimension Df in (1, 3) (dimensionless). Not used by ``bcca``.
    prefactor : float, default :data:`DEFAULT_PREFACTOR` (1.3)
        Target fractal prefactor kf > 0 (dimensionless); tuned aggregation typically reaches 1.2-1.8. Not used by
        ``bcca``.
    method : {"pca", "cca", "bcca"}, default :data:`DEFAULT_METHOD` ("pca")
        ``pca``: one sphere at a time, tuned. ``cca``: tuned pca subclusters of ``subcluster`` spheres joined
        pairwise, hierarchically, tuned. ``bcca``: monomers joined pairwise ballistically, untuned (Df near 1.9
        whatever ``fractal_dimension`` says).
    seed : int or None, default None
        Seed of :func:`numpy.random.default_rng`; an int makes the aggregate reproducible (None is recorded as -1).
    overlap : float, default 0.0
        Contact overlap, in the caller's length unit (d = 1 in DEM), in [0, ``radius`` / 2]: contacts are made at
        centre distance 2 ``radius`` - ``overlap`` (for JKR, the equilibrium overlap).
    radius : float, default 0.5
        Sphere radius a > 0, in the caller's length unit (0.5 = d/2 in DEM).
    subcluster : int, default 16
        Size of the pca subclusters of ``cca``, 2 to 10^4 spheres (dimensionless); recorded as 0 for other methods.
    attempts : int, default 2000
        Placement tries per merge, 1 to 10^7 (dimensionless).

    Returns
    -------
    ase.Atoms
        ``n`` spheres (symbol ``X``), positions in the caller's length unit. ``atoms.arrays['radius']``: per-sphere
        radii (same unit). ``atoms.info``: the request (``method``, ``fractal_dimension``, ``prefactor``, ``seed``,
        ``overlap``, ``contact_distance`` = 2 radius - overlap, ``subcluster``), ``untuned_merges`` (the number of
        untuned random contacts made) and ``growth``: a (K, 2) array of (size, Rg) of every cluster formed on the
        way, Rg in the caller's length unit (the report's Figure 5 is this curve for one aggregate; not written to
        files, see :func:`write_aggregate`).

    Raises
    ------
    ParameterError
        A parameter is out of its range or ``method`` is unknown.
    AggregationError
        A tuned merge making more than :data:`UNTUNED_BELOW` spheres cannot reach (Df, kf) in ``attempts`` tries
        (change kf, typically 1.2-1.8, or Df), or a random or ballistic join finds no place without overlap.

    Notes
    -----
    Tuned merges place the second cluster's centre of mass at the distance Gamma from the first one's given by the
    parallel-axis theorem and the fractal law (Filippov et al. 2000, sec. 2); pca is the case N2 = 1. Merges that
    make at most :data:`UNTUNED_BELOW` spheres may be untuned random contacts (two monomers cannot have an
    arbitrary Rg); their count is ``info['untuned_merges']``. Ballistic joins follow Meakin (1984) and Jullien &
    Botet (1987). Derivation and placement: ``docs/aggregates.md``.
    """
    n = check_int("n", n, 1, MAX_SPHERES)
    df = check_real("fractal_dimension", fractal_dimension, 1.0, 3.0, lo_open=True, hi_open=True)
    kf = check_real("prefactor", prefactor, 0.0, None, lo_open=True)
    if method not in METHODS:
        raise ParameterError("method", method, f"one of {', '.join(METHODS)}")
    a = check_real("radius", radius, 0.0, None, lo_open=True)
    overlap = check_real("overlap", overlap, 0.0, MAX_OVERLAP_FRACTION * a)  # no contact law holds past it
    subcluster = check_int("subcluster", subcluster, 2, 10_000)
    attempts = check_int("attempts", attempts, 1, 10_000_000)
    seed = None if seed is None else check_int("seed", seed, 0, MAX_SEED)
    rng = np.random.default_rng(seed)
    contact = 2.0 * a - overlap
    growth: list[tuple[int, float]] = []  # (size, Rg) of every cluster made on the way

    if method == "pca":
        cluster, untuned = _grow_pca(n, df, kf, a, contact, rng, attempts, UNTUNED_BELOW, growth)
    elif method == "cca":
        cluster, untuned = _grow_cca(n, subcluster, df, kf, a, contact, rng, attempts, growth)
    else:
        cluster, untuned = _grow_bcca(n, a, contact, rng, attempts, growth), 0
    return _as_atoms(cluster, a, growth, method=method, fractal_dimension=df, prefactor=kf,
                     seed=-1 if seed is None else seed, overlap=overlap, contact_distance=contact,
                     untuned_merges=untuned, subcluster=subcluster if method == "cca" else 0)


def write_aggregate(atoms: Atoms, path) -> None:
    """Write an aggregate as extxyz: positions, radii and the scalar request info.

    Parameters
    ----------
    atoms : ase.Atoms
        An aggregate as :func:`generate` returns it (positions and ``arrays['radius']`` in the caller's length
        unit, d = 1 in DEM).
    path : str or os.PathLike
        Output file.

    Returns
    -------
    None

    Notes
    -----
    ``atoms.info['growth']`` (the growth history) is not written: it stays in memory; ``atoms`` is not modified.
    """
    if not isinstance(atoms, Atoms):
        raise ParameterError("atoms", type(atoms).__name__, "an aggregate as ase.Atoms (generate(...))")
    check_path("path", path)
    out = atoms.copy()
    out.info = {k: v for k, v in atoms.info.items() if k != "growth"}
    ase.io.write(path, out, format="extxyz")


__all__ = ["MAX_SPHERES", "MAX_SEED", "SPHERE_RADIUS", "DEFAULT_SUBCLUSTER", "DEFAULT_ATTEMPTS", "METHODS",
           "DEFAULT_FRACTAL_DIMENSION", "DEFAULT_PREFACTOR", "DEFAULT_METHOD", "UNTUNED_BELOW", "OVERLAP_TOL",
           "AggregationError", "fractal_rg", "generate", "write_aggregate"]
