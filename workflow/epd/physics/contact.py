"""Hertz contact and the time-step stability limits it imposes.

With real ZrO2 stiffness (E = 205 GPa) the overdamped limit gamma/k is about 1e-12 s,
so seconds of deposition need contact softening (a smaller effective modulus), which the
scene sets explicitly and the deck reports.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def effective_modulus(young1_Pa, poisson1, young2_Pa=None, poisson2=None):
    """Hertz effective modulus E* = 1 / ((1-nu1^2)/E1 + (1-nu2^2)/E2) in Pa.

    With only one material given, both bodies are of it. ``young2_Pa = inf`` is a rigid wall.
    """
    if young2_Pa is None:
        young2_Pa, poisson2 = young1_Pa, poisson1
    inv = (1.0 - np.asarray(poisson1) ** 2) / np.asarray(young1_Pa, dtype=float)
    inv = inv + np.where(np.isinf(young2_Pa), 0.0, (1.0 - np.asarray(poisson2) ** 2) / np.where(np.isinf(young2_Pa), 1.0, young2_Pa))
    return 1.0 / inv


def effective_shear_modulus(young_Pa, poisson):
    """Mindlin effective shear modulus of two bodies of one material, G* = E / (4 (2-nu)(1+nu)), in Pa.

    G* = 1/((2-nu1)/G1 + (2-nu2)/G2) with G = E/(2 (1+nu)); the tangential contact stiffness is 8 G* a,
    a = sqrt(R* delta) the contact radius (LAMMPS ``tangential mindlin NULL``).
    """
    nu = np.asarray(poisson, dtype=float)
    return np.asarray(young_Pa, dtype=float) / (4.0 * (2.0 - nu) * (1.0 + nu))


def effective_radius(a1, a2=np.inf):
    """Hertz effective radius R* = a1 a2/(a1 + a2) in m; a2 = inf for a flat wall gives a1."""
    a1 = np.asarray(a1, dtype=float)
    a2 = np.asarray(a2, dtype=float)
    return np.where(np.isinf(a2), a1, a1 * a2 / np.where(np.isinf(a2), 1.0, a1 + a2))


def hertz_force(overlap, E_star, R_star):
    """Hertz normal force (N): F = (4/3) E* sqrt(R*) delta^{3/2}; zero for delta <= 0."""
    d = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    return (4.0 / 3.0) * E_star * np.sqrt(R_star) * d**1.5


def hertz_stiffness(overlap, E_star, R_star):
    """Hertz tangent stiffness dF/d delta = 2 E* sqrt(R* delta) (N/m)."""
    d = np.maximum(np.asarray(overlap, dtype=float), 0.0)
    return 2.0 * E_star * np.sqrt(R_star * d)


def hertz_overlap_for_force(force, E_star, R_star):
    """Overlap (m) at which the Hertz force equals ``force`` (N >= 0): inverse of hertz_force."""
    f = np.asarray(force, dtype=float)
    if np.any(f < 0):
        raise InputError("force", f, "must be >= 0 N")
    return (3.0 * f / (4.0 * E_star * np.sqrt(R_star))) ** (2.0 / 3.0)


def softening_for_overlap(force_N, R_star_m, overlap_m, young_Pa, poisson):
    """The contact softening s (Young's modulus used = s x young_Pa, both bodies of one material) at which the
    Hertz overlap under ``force_N`` equals ``overlap_m``: E* = 3 F / (4 sqrt(R*) delta^{3/2}) over the true E*.

    A larger s (stiffer) overlaps less: the softest modulus whose overlap stays within ``overlap_m``.
    """
    f, r, d = (np.asarray(x, dtype=float) for x in (force_N, R_star_m, overlap_m))
    if np.any(f < 0) or np.any(~(r > 0)) or np.any(~(d > 0)):
        raise InputError("softening_for_overlap", (force_N, R_star_m, overlap_m), "F >= 0 N, R* > 0 m, overlap > 0 m")
    e_star = 3.0 * f / (4.0 * np.sqrt(r) * d**1.5)
    return e_star / effective_modulus(young_Pa, poisson)


def overdamped_dt_limit(gamma, stiffness):
    """Stability limit of the overdamped (Brownian) Euler step for a spring: dt < gamma/k (s)."""
    return np.asarray(gamma, dtype=float) / np.asarray(stiffness, dtype=float)


#: largest eigenvalue of the central-force stiffness matrix of a close-packed lattice of springs k, in units of k:
#: 2D triangular lattice 6 (zone-boundary M point), 3D fcc 8 (X point); a single pair has 2 (relative coordinate)
LATTICE_STIFFNESS_EIGENVALUE = {2: 6.0, 3: 8.0}


def overdamped_lattice_dt_limit(gamma, stiffness, dimension: int):
    """Euler stability limit (s) of an overdamped close-packed cluster of contacts of stiffness k (N/m).

    x_{n+1} = x_n - dt/gamma K x_n is stable for dt < 2 gamma / lambda_max(K). A bonded pair has lambda_max = 2k, so
    its bound is gamma/k (:func:`overdamped_dt_limit`); a close-packed cluster, every contact loaded the same, has
    lambda_max = 6k in 2D (triangular) and 8k in 3D (fcc), so dt < gamma/(3k) and gamma/(4k).
    """
    lam = LATTICE_STIFFNESS_EIGENVALUE[int(dimension)]
    return 2.0 * np.asarray(gamma, dtype=float) / (lam * np.asarray(stiffness, dtype=float))


def inertial_stability_edge(mass, stiffness, gamma, eigenvalue=2.0):
    """Linear stability edge (s) of the inertial step as LAMMPS runs it: velocity Verlet (fix nve/sphere) with
    the Stokes drag -gamma v added in post_force (fix viscous or fix langevin), which sees the half-step velocity.

    For a mode of stiffness K = eigenvalue * k on a mass m the step maps (x_n, v_{n-1/2}) by
    [[1 - w, 1 - c], [-w, 1 - c]], w = K dt^2/m, c = gamma dt/m; it is stable (Jury) for c < 2 and
    w < 4 - 2c, i.e. below dt_e = 4 m / (gamma + sqrt(gamma^2 + 4 K m)). Limits: K -> 0 gives the explicit
    drag's 2 m/gamma, gamma -> 0 Verlet's 2 sqrt(m/K). The drag makes the edge stricter than either: with the
    Fig. 3 contact (m/gamma = 0.23 us, sqrt(m/k) = 0.28 us) a bonded pair's edge is 0.93 sqrt(m/k), not
    sqrt(2) sqrt(m/k). ``eigenvalue``: 2 for a pair (relative coordinate of two equal particles), 6 / 8 for a
    close-packed cluster in 2D / 3D (:data:`LATTICE_STIFFNESS_EIGENVALUE`).
    """
    m = np.asarray(mass, dtype=float)
    g = np.asarray(gamma, dtype=float)
    K = np.asarray(eigenvalue, dtype=float) * np.asarray(stiffness, dtype=float)
    return 4.0 * m / (g + np.sqrt(g * g + 4.0 * K * m))


def inertial_dt_limit(mass, stiffness, gamma, eigenvalue=2.0):
    """The inertial step limit (s): half :func:`inertial_stability_edge`, as gamma/k is half overdamped Euler's
    edge 2 gamma/k (so a limit means the same in both integrators). stiffness 0 gives m/gamma."""
    return 0.5 * inertial_stability_edge(mass, stiffness, gamma, eigenvalue)
