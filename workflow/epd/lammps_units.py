"""SI <-> LAMMPS ``units micro`` conversion: the only place that knows LAMMPS units.

``units micro``: length um, mass picogram, time us, energy picogram um^2/us^2 = 1e-15 J,
force picogram um/us^2 = 1e-9 N, temperature K, charge picocoulomb, field V/um,
pressure (and Young's modulus) picogram/(um us^2) = 1e3 Pa, density picogram/um^3 = 1e3 kg/m^3,
drag coefficient (force/velocity) picogram/us = 1e-9 kg/s.

The qE -> force catch. LAMMPS defines ``qe2f = 1`` in ``units micro``, so ``fix efield`` applies
``F = q E`` *in LAMMPS numbers* (1 pC x 1 V/um -> 1 force unit = 1e-9 N), whereas physically
1 pC x 1 V/um = 1e-6 N. The deck therefore never uses physical charges with ``fix efield``: it
chooses a reference field ``E_ref`` and gives each particle the *electrophoretic charge*
``q = F_drift / (QE2F_MICRO * E_ref)`` in LAMMPS numbers (see :func:`efield_charge_to_lammps`),
so that LAMMPS applies exactly ``F_drift = gamma mu E``. ``QE2F_MICRO`` is checked against a
one-particle LAMMPS run in tests/effects/test_drift.py.
"""

from __future__ import annotations

import numpy as np

LENGTH = 1e-6  # m per um
TIME = 1e-6  # s per us
MASS = 1e-15  # kg per pg
FORCE = MASS * LENGTH / TIME**2  # N per LAMMPS force unit (1e-9)
ENERGY = FORCE * LENGTH  # J per LAMMPS energy unit (1e-15)
VELOCITY = LENGTH / TIME  # m/s per um/us (1)
DRAG = FORCE / VELOCITY  # kg/s per pg/us (1e-9)
PRESSURE = FORCE / LENGTH**2  # Pa per LAMMPS pressure unit (1e3)
DENSITY = MASS / LENGTH**3  # kg/m^3 per pg/um^3 (1e3)
CHARGE = 1e-12  # C per pC
FIELD = 1.0 / LENGTH  # V/m per V/um (1e6)
BOLTZ_MICRO = 1.3806504e-8  # LAMMPS force->boltz in units micro (fJ/K)
QE2F_MICRO = 1.0  # LAMMPS force->qe2f in units micro (see module docstring)
UNITS = "micro"


def _f(x):
    return np.asarray(x, dtype=float) if np.ndim(x) else float(x)


def length_to_lammps(m):
    return _f(m) / LENGTH


def length_from_lammps(um):
    return _f(um) * LENGTH


def time_to_lammps(s):
    return _f(s) / TIME


def time_from_lammps(us):
    return _f(us) * TIME


def mass_to_lammps(kg):
    return _f(kg) / MASS


def mass_from_lammps(pg):
    return _f(pg) * MASS


def force_to_lammps(n):
    return _f(n) / FORCE


def force_from_lammps(f):
    return _f(f) * FORCE


def energy_to_lammps(j):
    return _f(j) / ENERGY


def energy_from_lammps(e):
    return _f(e) * ENERGY


def velocity_to_lammps(m_s):
    return _f(m_s) / VELOCITY


def velocity_from_lammps(v):
    return _f(v) * VELOCITY


def drag_to_lammps(kg_s):
    return _f(kg_s) / DRAG


def drag_from_lammps(g):
    return _f(g) * DRAG


def pressure_to_lammps(pa):
    return _f(pa) / PRESSURE


def pressure_from_lammps(p):
    return _f(p) * PRESSURE


def density_to_lammps(kg_m3):
    return _f(kg_m3) / DENSITY


def density_from_lammps(d):
    return _f(d) * DENSITY


def field_to_lammps(v_m):
    return _f(v_m) / FIELD


def field_from_lammps(v_um):
    return _f(v_um) * FIELD


def charge_to_lammps(c):
    """A physical charge in C -> pC. Not for fix efield (see efield_charge_to_lammps)."""
    return _f(c) / CHARGE


def charge_from_lammps(pc):
    return _f(pc) * CHARGE


def efield_charge_to_lammps(force_N, field_ref_lammps):
    """LAMMPS ``q`` that makes ``fix efield`` with field ``field_ref_lammps`` (V/um, LAMMPS number)
    apply the force ``force_N`` (N): q = F_lammps / (qe2f E_ref)."""
    return force_to_lammps(force_N) / (QE2F_MICRO * field_ref_lammps)


def efield_force_from_lammps(q_lammps, field_lammps):
    """Force in N that ``fix efield`` applies to a LAMMPS charge ``q_lammps`` in field ``field_lammps``."""
    return force_from_lammps(QE2F_MICRO * _f(q_lammps) * _f(field_lammps))
