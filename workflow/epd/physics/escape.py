"""Thermal escape of a bound pair from a well of its pair potential (Kramers, overdamped).

A pair whose relative coordinate sits in a well of depth dE (the climb to the well's exit: the barrier top,
or the gap where the pair stops counting as bound) leaves it, in the overdamped limit, after a mean time

    tau = tau_D exp(dE / kT)

(Kramers' rate in the high-friction limit; the prefactor tau_D is a diffusion time of the well's scale).
The exact mean first-passage time of overdamped motion up a linear ramp of force F (the steepest shape of a
climb for a given largest force) is

    tau_ramp = tau_D (exp(x) - 1 - x),   x = dE / kT,   tau_D = (kT / F)^2 / D,

so with F the largest restoring force along the climb, tau_D = (kT/F)^2/D is the smallest prefactor the
climb allows: the estimate errs towards early escape. D is the relative diffusion coefficient of the pair,
D = kT/(6 pi eta) (1/a_i + 1/a_j) (Stokes-Einstein, paper Eq. 2 without hydrodynamic interactions).
"""

from __future__ import annotations

import numpy as np

from ..constants import K_B
from ..errors import InputError


def relative_diffusion_m2_s(a1_m, a2_m, viscosity_Pa_s, temperature_K):
    """D_rel = kT/(6 pi eta) (1/a1 + 1/a2) (m^2/s): diffusion of the gap of two free spheres."""
    a1, a2 = np.asarray(a1_m, dtype=float), np.asarray(a2_m, dtype=float)
    return K_B * temperature_K / (6.0 * np.pi * viscosity_Pa_s) * (1.0 / a1 + 1.0 / a2)


def ramp_diffusion_time_s(force_N, temperature_K, diffusion_m2_s):
    """tau_D = (kT/F)^2 / D (s): the diffusion time of the thermal length kT/F of a restoring force F (N > 0)."""
    f = np.asarray(force_N, dtype=float)
    if np.any(~(f > 0)):
        raise InputError("force_N", f, "a restoring force > 0 N")
    return (K_B * temperature_K / f) ** 2 / np.asarray(diffusion_m2_s, dtype=float)


def log_escape_time(depth_kT, tau_D_s):
    """ln(tau / 1 s) of tau = tau_D exp(depth/kT): finite for any depth (exp(1500) overflows a double)."""
    return np.log(np.asarray(tau_D_s, dtype=float)) + np.asarray(depth_kT, dtype=float)


def escape_time_s(depth_kT, tau_D_s):
    """Kramers-like escape time tau = tau_D exp(depth/kT) (s); inf where it overflows."""
    with np.errstate(over="ignore"):
        return np.asarray(tau_D_s, dtype=float) * np.exp(np.asarray(depth_kT, dtype=float))


def ramp_first_passage_time_s(depth_kT, tau_D_s):
    """Exact mean first-passage time (s) up a linear ramp of height depth (kT), reflecting at its foot:
    tau_D (exp(x) - 1 - x). At x >> 1 it equals :func:`escape_time_s`; it is never larger."""
    x = np.asarray(depth_kT, dtype=float)
    with np.errstate(over="ignore"):
        return np.asarray(tau_D_s, dtype=float) * (np.expm1(x) - x)
