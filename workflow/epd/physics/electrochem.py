"""Cathode electrolysis, Nernst layer, pH closures, conductivity and local field (paper Eqs. 9-13).

(Over 400 lines on purpose: Eqs. 9-13 form one chain, base excess -> profile -> ion inventory -> pH, kappa,
conductivity, field, on one CathodeConditions object; splitting it would spread one model over modules.)

Cathode reaction (Eq. 9): 2 H2O + 2 e- -> H2 + 2 OH-, galvanostatic at current density j (A/m^2):
one OH- per electron, i.e. an OH- flux j/F (mol m^-2 s^-1) into the suspension at x = 0.

All quantities SI: concentrations in mol/m^3 (1 mM = 1 mmol/l = 1 mol/m^3), x in m, t in s,
j in A/m^2, D in m^2/s, kappa in 1/m, conductivity in S/m, field in V/m. Every function is
numpy-vectorised (inputs broadcast) and free of overflow, NaN and warnings for pH 0-14,
x 0-10 mm, t 0-1000 s, j 0-100 A/m^2, c_Mg 0-10 mol/m^3.

Transport of the generated base (Eqs. 10-13)
--------------------------------------------
``Delta(x, t) = c_OH(x, t) - c0`` is the excess of generated base, driven by Fick's law (Eq. 10)
with a single diffusion coefficient ``D`` (default ``D_H`` = 9.31e-9 m^2/s, the value the paper uses:
it gives the paper's +0.34 mM and 154 um after 2 s at 0.2 mA/cm^2).

- Eq. 11, surface excess: ``Delta(0, t) = 2 j sqrt(t) / (F sqrt(pi D))`` (m = n = 2 cancel).
- Eq. 12, Nernst layer: ``delta_N = F D Delta(0, t) / j = 2 sqrt(D t / pi)``.
- Eq. 13, ``profile="linear"``: ``Delta = Delta(0,t) (1 - x/delta_N)`` inside, 0 beyond delta_N.
  Right surface value and surface flux, but it holds only 2/pi of the produced OH- (j t / F).
- ``profile="exact"``: constant-flux solution of Fick's law,
  ``Delta = (2 j / F) sqrt(t / D) ierfc(x / (2 sqrt(D t)))``, holding exactly j t / F.

Closures to pH
--------------
``closure="paper"`` (the paper's printed closure, its second Eqs. 12-13):
  ``c0 = c_H0 + 2 c_Mg`` (neutrality c_H + 2 c_Mg = c_OH at t = 0), ``K = c_H0 (c_H0 + 2 c_Mg)``,
  ``c_OH = c0 + Delta``, ``c_H = K / c_OH``. No acid anion (c_A = 0); the cation that accompanies the
  generated OH- (the spectator cation, below) is whatever electroneutrality requires:
  ``c_counter = c_OH - c_H - 2 c_Mg = Delta (1 + c_H0/(c0 + Delta)) >= 0``.
  At pH0 4 this keeps the surface pH near 5 for tens of seconds. K is not Kw: the closure is meant for
  the acidic suspensions of the paper; for basic pH0 (K << Kw) the computed pH can exceed 14.

``closure="equilibrium"`` (physically consistent):
  water equilibrium ``c_H c_OH = Kw`` (1e-14 M^2 = 1e-8 (mol/m^3)^2, 25 C, independent of
  ``temperature_K``) with electroneutrality. The bulk is a strong monoprotic acid HA (anion A-, taken
  as Cl-) plus fully dissolved Mg(OH)2 at the initial pH: ``c_A = c_H0 + 2 c_Mg - Kw/c_H0`` (fixed).
  The generated OH- arrives with a monovalent spectator cation M+ (electroneutrality; physically the
  cations migrating in), ``c_counter = Delta``. Proton balance
  ``c_H - c_OH = (c_H0 - Kw/c_H0) - Delta =: P`` is solved cancellation- and overflow-free:
  ``c_H = 2 Kw / (r - P)`` for P < 0 and ``(P + r)/2`` otherwise, with ``r = hypot(P, 2 sqrt(Kw))``.
  At pH0 4, 0.2 mA/cm^2, no Mg the surface passes pH 6.3 (ZrO2 IEP) at about 0.17 s.

Mg2+ is a spectator in both closures (Mg(OH)2 precipitation at high pH is not modelled).

Ions and diffusion coefficients used for kappa (Eq. 8) and conductivity
-----------------------------------------------------------------------
H+ (D_H), OH- (D_OH), Mg2+ (D_MG), A- = Cl- (D_CL), spectator M+ = Na+ (``D_COUNTER`` = 1.334e-9 m^2/s).
Conductivity (Nernst-Einstein, dilute): ``sigma = F^2/(R T) sum z_i^2 D_i c_i``; local field under
constant current ``E = j / sigma``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..constants import (
    D_CL,
    D_H,
    D_MG,
    D_OH,
    FARADAY,
    KW_MOL2_PER_M6,
    R_GAS,
    TEMPERATURE,
    WATER_EPS_R,
)
from ..errors import InputError
from .debye import debye_kappa

__all__ = [
    "CLOSURES",
    "PROFILES",
    "D_COUNTER",
    "ION_NAMES",
    "ION_VALENCES",
    "CathodeConditions",
    "LocalState",
    "ProfileComparison",
    "ierfc",
    "surface_excess_mol_m3",
    "nernst_layer_thickness_m",
    "base_excess_linear",
    "base_excess_exact",
    "base_excess",
    "base_inventory_mol_m2",
    "compare_profiles",
    "closure_paper",
    "closure_equilibrium",
    "conductivity_S_m",
    "local_state",
    "local_state_from_excess",
    "surface_ph",
    "ph_crossing_time_s",
    "ph_range",
    "c_h_from_ph",
    "ph_from_c_h",
]

CLOSURES = ("paper", "equilibrium")
PROFILES = ("linear", "exact")

#: Diffusion coefficient of the monovalent spectator cation M+ that accompanies the generated OH-
#: (Na+ at 25 C), m^2/s.
D_COUNTER = 1.334e-9

#: Order of the ions in LocalState / ion arrays, with valences and diffusion coefficients (m^2/s).
ION_NAMES = ("H+", "OH-", "Mg2+", "A-", "M+")
ION_VALENCES = (1, -1, 2, -1, 1)
ION_DIFFUSIVITIES = (D_H, D_OH, D_MG, D_CL, D_COUNTER)

_SQRT_PI = math.sqrt(math.pi)
_IERFC_ZMAX = 26.0  # beyond this ierfc(z) < 1e-297: returned as exactly 0 (no underflow)


# ---------------------------------------------------------------------------------------------
# small helpers
# ---------------------------------------------------------------------------------------------
def c_h_from_ph(ph):
    """H+ concentration in mol/m^3 from pH (pH = -log10(c_H / (1 mol/l)))."""
    return np.power(10.0, 3.0 - np.asarray(ph, dtype=float))


def ph_from_c_h(c_h_mol_m3):
    """pH from the H+ concentration in mol/m^3 (ideal solution, activity = concentration)."""
    return 3.0 - np.log10(np.asarray(c_h_mol_m3, dtype=float))


def _nonneg_array(name, value):
    a = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(a)) or np.any(a < 0.0):
        bad = a[~(np.isfinite(a) & (a >= 0.0))].ravel()[0] if a.ndim else float(a)
        raise InputError(name, float(bad), "finite values >= 0")
    return a


def _check_choice(name, value, allowed):
    if value not in allowed:
        raise InputError(name, value, "one of " + ", ".join(repr(a) for a in allowed))


# ---------------------------------------------------------------------------------------------
# transport: Eqs. 11-13 and the exact constant-flux solution
# ---------------------------------------------------------------------------------------------
def ierfc(z):
    """First integral of erfc, ierfc(z) = exp(-z^2)/sqrt(pi) - z erfc(z) (dimensionless), z >= 0.

    ierfc(0) = 1/sqrt(pi); ierfc(z) ~ exp(-z^2)/(2 sqrt(pi) z^2) for large z. Values beyond
    z = 26 (< 1e-297) are returned as 0 exactly, so +inf and huge z give 0 without warnings.
    """
    from scipy.special import erfc

    z = np.asarray(z, dtype=float)
    zc = np.minimum(z, _IERFC_ZMAX)
    val = np.exp(-zc * zc) / _SQRT_PI - zc * erfc(zc)
    return np.where(z > _IERFC_ZMAX, 0.0, np.maximum(val, 0.0))


def surface_excess_mol_m3(current_density_A_m2, t_s, D=D_H):
    """Surface excess of generated OH-, c_OH(0,t) - c0 in mol/m^3 (paper Eq. 11).

    Delta(0, t) = 2 m j sqrt(t) / (n F sqrt(pi D)) with m = n = 2. ``D`` in m^2/s (default: the
    paper's D_H = 9.31e-9). +0.343 mol/m^3 after 2 s at 2 A/m^2 (0.2 mA/cm^2).
    """
    j = np.asarray(current_density_A_m2, dtype=float)
    t = np.asarray(t_s, dtype=float)
    return 2.0 * j * np.sqrt(t) / (FARADAY * math.sqrt(math.pi * D))


def nernst_layer_thickness_m(t_s, D=D_H):
    """Nernst diffusion layer thickness delta_N in m (paper Eq. 12).

    delta_N = (n/m) F D (c_OH(0,t) - c0) / j = 2 sqrt(D t / pi) (independent of j);
    154 um after 2 s with the paper's D = 9.31e-9 m^2/s.
    """
    t = np.asarray(t_s, dtype=float)
    return 2.0 * np.sqrt(D * t / math.pi)


def base_excess_linear(x_m, t_s, current_density_A_m2, D=D_H):
    """Generated-base excess Delta(x, t) in mol/m^3 for the paper's linear profile (Eq. 13).

    Delta = Delta(0,t) (1 - x/delta_N) for x < delta_N, 0 beyond. Written as
    max(Delta(0,t) - j x/(F D), 0) (the gradient is the surface flux j/(F D)), so t = 0 and j = 0
    need no division.
    """
    x = np.asarray(x_m, dtype=float)
    j = np.asarray(current_density_A_m2, dtype=float)
    d0 = surface_excess_mol_m3(j, t_s, D)
    return np.maximum(d0 - j * x / (FARADAY * D), 0.0)


def base_excess_exact(x_m, t_s, current_density_A_m2, D=D_H):
    """Generated-base excess Delta(x, t) in mol/m^3, exact constant-flux solution of Fick's law (Eq. 10).

    Delta = (2 j / F) sqrt(t / D) ierfc(x / (2 sqrt(D t))); flux -D dDelta/dx = j/F at x = 0,
    surface value equal to Eq. 11, inventory j t / F. t = 0 gives 0 (no division by zero).
    """
    x = np.asarray(x_m, dtype=float)
    t = np.asarray(t_s, dtype=float)
    j = np.asarray(current_density_A_m2, dtype=float)
    x, t = np.broadcast_arrays(x, t)
    denom = 2.0 * np.sqrt(D * t)
    pos = denom > 0.0
    z = np.divide(x, denom, out=np.full(x.shape, np.inf), where=pos)
    z = np.where(pos | (x > 0.0), z, 0.0)  # x = 0, t = 0: z = 0 (the amplitude is 0 anyway)
    return (2.0 * j / FARADAY) * np.sqrt(t / D) * ierfc(z)


def base_excess(x_m, t_s, current_density_A_m2, D=D_H, profile="linear"):
    """Generated-base excess Delta(x, t) in mol/m^3; ``profile`` "linear" (Eq. 13) or "exact"."""
    _check_choice("profile", profile, PROFILES)
    if profile == "linear":
        return base_excess_linear(x_m, t_s, current_density_A_m2, D)
    return base_excess_exact(x_m, t_s, current_density_A_m2, D)


def base_inventory_mol_m2(t_s, current_density_A_m2, D=D_H, profile="exact"):
    """Generated OH- held by a profile, integral of Delta dx in mol/m^2 (analytic).

    exact: j t / F (all produced OH-); linear: (1/2) delta_N Delta(0,t) = (2/pi) j t / F.
    ``D`` only enters through the profile shape, not the totals.
    """
    _check_choice("profile", profile, PROFILES)
    produced = np.asarray(current_density_A_m2, dtype=float) * np.asarray(t_s, dtype=float) / FARADAY
    return produced if profile == "exact" else (2.0 / math.pi) * produced


@dataclass(frozen=True)
class ProfileComparison:
    """Linear (Eq. 13) vs exact (ierfc) profile at one time.

    inventories in mol/m^2, ``inventory_ratio`` = linear/exact (= 2/pi), ``max_abs_difference_mol_m3``
    = max_x ``|Delta_exact - Delta_linear|`` at ``x_of_max_difference_m``, ``nernst_layer_m`` = delta_N.
    """

    t_s: float
    inventory_linear_mol_m2: float
    inventory_exact_mol_m2: float
    inventory_ratio: float
    max_abs_difference_mol_m3: float
    x_of_max_difference_m: float
    surface_excess_mol_m3: float
    nernst_layer_m: float


def compare_profiles(t_s, current_density_A_m2, D=D_H, points=4001):
    """Report the difference between the linear (Eq. 13) and the exact constant-flux profile.

    Scalar ``t_s`` (s) and ``current_density_A_m2``; the maximum difference is searched on a grid of
    ``points`` over 0..6 delta_N. Returns a ``ProfileComparison``.
    """
    t = float(t_s)
    j = float(current_density_A_m2)
    dn = float(nernst_layer_thickness_m(t, D))
    inv_lin = float(base_inventory_mol_m2(t, j, D, "linear"))
    inv_ex = float(base_inventory_mol_m2(t, j, D, "exact"))
    if dn > 0.0 and j > 0.0:
        x = np.linspace(0.0, 6.0 * dn, int(points))
        diff = np.abs(base_excess_exact(x, t, j, D) - base_excess_linear(x, t, j, D))
        k = int(np.argmax(diff))
        dmax, xmax = float(diff[k]), float(x[k])
    else:
        dmax, xmax = 0.0, 0.0
    return ProfileComparison(
        t_s=t,
        inventory_linear_mol_m2=inv_lin,
        inventory_exact_mol_m2=inv_ex,
        inventory_ratio=2.0 / math.pi,
        max_abs_difference_mol_m3=dmax,
        x_of_max_difference_m=xmax,
        surface_excess_mol_m3=float(surface_excess_mol_m3(j, t, D)),
        nernst_layer_m=dn,
    )


# ---------------------------------------------------------------------------------------------
# closures
# ---------------------------------------------------------------------------------------------
def closure_paper(excess_mol_m3, c_h0_mol_m3, c_mg_mol_m3):
    """The paper's printed closure (second Eqs. 12-13). Returns (c_H, c_OH, c_A, c_counter) in mol/m^3.

    c0 = c_H0 + 2 c_Mg, K = c_H0 c0, c_OH = c0 + Delta, c_H = K / c_OH, c_A = 0,
    c_counter = c_OH - c_H - 2 c_Mg = Delta (1 + c_H0 / c_OH) (electroneutral, cancellation-free).
    """
    d = np.asarray(excess_mol_m3, dtype=float)
    c_h0 = np.asarray(c_h0_mol_m3, dtype=float)
    c_mg = np.asarray(c_mg_mol_m3, dtype=float)
    c0 = c_h0 + 2.0 * c_mg
    c_oh = c0 + d
    c_h = c_h0 * (c0 / c_oh)
    c_counter = d * (1.0 + c_h0 / c_oh)
    c_a = np.zeros(np.broadcast(d, c_h0, c_mg).shape)
    return c_h, c_oh, c_a, c_counter


def closure_equilibrium(excess_mol_m3, c_h0_mol_m3, c_mg_mol_m3, kw=KW_MOL2_PER_M6):
    """Water equilibrium + electroneutrality closure. Returns (c_H, c_OH, c_A, c_counter) in mol/m^3.

    c_A = c_H0 + 2 c_Mg - Kw/c_H0 (strong-acid anion, fixed; must be >= 0: see CathodeConditions),
    c_counter = Delta (spectator cation of the generated base), proton balance
    c_H - c_OH = P = (c_H0 - Kw/c_H0) - Delta with c_H c_OH = Kw, solved without cancellation.
    ``kw`` in (mol/m^3)^2.
    """
    d = np.asarray(excess_mol_m3, dtype=float)
    c_h0 = np.asarray(c_h0_mol_m3, dtype=float)
    c_mg = np.asarray(c_mg_mol_m3, dtype=float)
    oh0 = kw / c_h0
    c_a = np.maximum(c_h0 + 2.0 * c_mg - oh0, 0.0)
    p = (c_h0 - oh0) - d
    r = np.hypot(p, 2.0 * math.sqrt(kw))
    neg = p < 0.0
    # P < 0: c_H small -> c_H = 2Kw/(r - P), c_OH = (r - P)/2; P >= 0: c_H = (P + r)/2, c_OH = 2Kw/(P + r)
    big = r + np.abs(p)
    c_h = np.where(neg, 2.0 * kw / big, 0.5 * big)
    c_oh = np.where(neg, 0.5 * big, 2.0 * kw / big)
    c_counter = d + np.zeros_like(c_h)
    c_a = c_a + np.zeros_like(c_h)
    return c_h, c_oh, c_a, c_counter


def conductivity_S_m(concentrations_mol_m3, valences, diffusivities_m2_s, temperature_K=TEMPERATURE):
    """Electrolyte conductivity in S/m, Nernst-Einstein: sigma = F^2/(R T) sum z_i^2 D_i c_i.

    Sequences of broadcastable concentration arrays (mol/m^3), signed valences and D_i (m^2/s).
    1 mM HCl: 0.0426 S/m.
    """
    total: np.ndarray | float = 0.0
    for c, z, d in zip(concentrations_mol_m3, valences, diffusivities_m2_s, strict=True):
        total = total + float(z) ** 2 * float(d) * np.asarray(c, dtype=float)
    return FARADAY**2 / (R_GAS * float(temperature_K)) * np.asarray(total, dtype=float)


# ---------------------------------------------------------------------------------------------
# conditions, local state
# ---------------------------------------------------------------------------------------------
def _finite_number(name, value, allowed, ok):
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise InputError(name, value, allowed) from None
    if not (math.isfinite(v) and ok(v)):
        raise InputError(name, value, allowed)
    return v


@dataclass(frozen=True)
class CathodeConditions:
    """Bulk and electrolysis conditions at the cathode (validated on construction).

    ph0: initial (bulk) pH, 0 < pH0 < 14. mg_mol_m3: dissolved Mg(OH)2 as Mg2+ in mol/m^3 (= mM), >= 0.
    current_density_A_m2: j >= 0 in A/m^2 (0.2 mA/cm^2 = 2 A/m^2). temperature_K > 0 (kappa, sigma;
    Kw stays the 25 C value). D_profile: diffusion coefficient of the base profile in m^2/s (default the
    paper's D_H). closure: "paper" | "equilibrium". profile: "linear" (Eq. 13) | "exact" (ierfc).
    eps_r: relative permittivity for kappa.

    The "equilibrium" closure needs a non-negative acid-anion concentration
    c_A = c_H0 + 2 c_Mg - Kw/c_H0: a strong acid plus Mg(OH)2 cannot make the bulk more basic than
    Mg(OH)2 alone, otherwise InputError("ph0", ...) names the allowed range.
    """

    ph0: float
    mg_mol_m3: float = 0.0
    current_density_A_m2: float = 2.0
    temperature_K: float = TEMPERATURE
    D_profile: float = D_H
    closure: str = "paper"
    profile: str = "linear"
    eps_r: float = WATER_EPS_R

    def __post_init__(self):
        set_ = object.__setattr__
        set_(self, "ph0", _finite_number("ph0", self.ph0, "0 < pH0 < 14", lambda v: 0.0 < v < 14.0))
        set_(self, "mg_mol_m3", _finite_number("mg_mol_m3", self.mg_mol_m3, "finite >= 0 (mol/m^3 = mM)", lambda v: v >= 0.0))
        set_(
            self,
            "current_density_A_m2",
            _finite_number("current_density_A_m2", self.current_density_A_m2, "finite >= 0 (A/m^2)", lambda v: v >= 0.0),
        )
        set_(self, "temperature_K", _finite_number("temperature_K", self.temperature_K, "finite > 0 (K)", lambda v: v > 0.0))
        set_(self, "D_profile", _finite_number("D_profile", self.D_profile, "finite > 0 (m^2/s)", lambda v: v > 0.0))
        set_(self, "eps_r", _finite_number("eps_r", self.eps_r, "finite > 0", lambda v: v > 0.0))
        _check_choice("closure", self.closure, CLOSURES)
        _check_choice("profile", self.profile, PROFILES)
        if self.closure == "equilibrium":
            c_h0, c_mg, kw = self.c_h0_mol_m3, self.mg_mol_m3, KW_MOL2_PER_M6
            c_a = c_h0 + 2.0 * c_mg - kw / c_h0
            if c_a < -1e-9 * (c_h0 + 2.0 * c_mg + kw / c_h0):
                # highest reachable pH0: c_H + 2 c_Mg = Kw/c_H  ->  c_H = Kw/(c_Mg + sqrt(c_Mg^2 + Kw))
                ph_max = float(ph_from_c_h(kw / (c_mg + math.hypot(c_mg, math.sqrt(kw)))))
                mg_min = 0.5 * (kw / c_h0 - c_h0)
                raise InputError(
                    "ph0",
                    self.ph0,
                    f"with closure='equilibrium' and mg_mM={c_mg:g} (strong acid + Mg(OH)2) the initial pH "
                    f"must be <= {ph_max:.6g}; or use mg_mM >= {mg_min:.6g} for ph0={self.ph0:g}",
                )

    @classmethod
    def from_lab_units(cls, ph0, mg_mM=0.0, current_density_mA_cm2=0.2, **kw):
        """Construct from mmol/l (= mol/m^3) and mA/cm^2 (x10 -> A/m^2)."""
        j = _finite_number("current_density_mA_cm2", current_density_mA_cm2, "finite >= 0 (mA/cm^2)", lambda v: v >= 0.0)
        return cls(ph0=ph0, mg_mol_m3=mg_mM, current_density_A_m2=10.0 * j, **kw)

    @property
    def c_h0_mol_m3(self) -> float:
        """Bulk H+ concentration in mol/m^3."""
        return float(c_h_from_ph(self.ph0))

    @property
    def current_density_mA_cm2(self) -> float:
        return self.current_density_A_m2 / 10.0


@dataclass(frozen=True)
class LocalState:
    """Local electrolyte state; every array has the broadcast shape of (x, t).

    Concentrations in mol/m^3: c_H, c_OH, c_Mg, c_A (acid anion, Cl-), c_counter (spectator cation of
    the generated base, Na+); base_excess = Delta(x, t); kappa_per_m (Eq. 8, every ion);
    conductivity_S_m; field_V_m = j / sigma.
    """

    pH: np.ndarray
    c_H: np.ndarray
    c_OH: np.ndarray
    c_Mg: np.ndarray
    c_A: np.ndarray
    c_counter: np.ndarray
    base_excess: np.ndarray
    kappa_per_m: np.ndarray
    conductivity_S_m: np.ndarray
    field_V_m: np.ndarray

    @property
    def concentrations(self) -> tuple:
        """(c_H, c_OH, c_Mg, c_A, c_counter) in the order of ION_NAMES / ION_VALENCES."""
        return (self.c_H, self.c_OH, self.c_Mg, self.c_A, self.c_counter)

    @property
    def debye_length_m(self) -> np.ndarray:
        return 1.0 / self.kappa_per_m

    def charge_imbalance(self) -> np.ndarray:
        """sum z_i c_i / sum ``|z_i|`` c_i (dimensionless, 0 for an electroneutral state)."""
        num = sum(z * c for z, c in zip(ION_VALENCES, self.concentrations, strict=True))
        den = sum(abs(z) * c for z, c in zip(ION_VALENCES, self.concentrations, strict=True))
        return num / den


def _closure(conditions, excess):
    c_h0, c_mg = conditions.c_h0_mol_m3, conditions.mg_mol_m3
    if conditions.closure == "paper":
        return closure_paper(excess, c_h0, c_mg)
    return closure_equilibrium(excess, c_h0, c_mg)


def local_state(conditions: CathodeConditions, x_m, t_s) -> LocalState:
    """Local electrolyte state at distance ``x_m`` (m, >= 0) from the cathode after ``t_s`` (s, >= 0).

    Broadcasts x and t (e.g. all particles at one time: x of shape (N,), scalar t). Pure numpy,
    no Python loop: Delta from the chosen profile (Eqs. 11-13 or ierfc), ion inventory from the
    chosen closure, kappa from Eq. 8 over all five ions, sigma = F^2/(RT) sum z^2 D c, E = j/sigma.
    """
    x = _nonneg_array("x_m", x_m)
    t = _nonneg_array("t_s", t_s)
    x, t = np.broadcast_arrays(x, t)
    c = conditions
    return local_state_from_excess(c, base_excess(x, t, c.current_density_A_m2, c.D_profile, c.profile))


def local_state_from_excess(conditions: CathodeConditions, excess_mol_m3) -> LocalState:
    """Local electrolyte state where the generated-base excess is ``excess_mol_m3`` (mol/m^3, >= 0).

    Everything in :func:`local_state` after the transport step depends on (x, t) only through the
    excess Delta(x, t): this is that part (closure, Eq. 8, conductivity, E = j/sigma), so that
    smooth functions of the state can be tabulated once in Delta (epd.physics.state_lookup).
    """
    c = conditions
    excess = np.asarray(excess_mol_m3, dtype=float)
    c_h, c_oh, c_a, c_counter = _closure(c, excess)
    c_mg = np.full(excess.shape, c.mg_mol_m3)
    ions = (c_h, c_oh, c_mg, c_a, c_counter)
    kappa = debye_kappa(ions, ION_VALENCES, c.eps_r, c.temperature_K)
    sigma = conductivity_S_m(ions, ION_VALENCES, ION_DIFFUSIVITIES, c.temperature_K)
    field = c.current_density_A_m2 / sigma
    return LocalState(
        pH=ph_from_c_h(c_h),
        c_H=c_h,
        c_OH=c_oh,
        c_Mg=c_mg,
        c_A=c_a,
        c_counter=c_counter,
        base_excess=np.asarray(excess, dtype=float),
        kappa_per_m=np.asarray(kappa, dtype=float),
        conductivity_S_m=np.asarray(sigma, dtype=float),
        field_V_m=np.asarray(field, dtype=float),
    )


def surface_ph(conditions: CathodeConditions, t_s):
    """pH at the cathode surface (x = 0) after ``t_s`` seconds (same for both profiles)."""
    t = _nonneg_array("t_s", t_s)
    excess = surface_excess_mol_m3(conditions.current_density_A_m2, t, conditions.D_profile)
    return ph_from_c_h(_closure(conditions, excess)[0])


def ph_crossing_time_s(conditions: CathodeConditions, target_pH, t_max_s=1000.0):
    """Time in s at which the surface pH first reaches ``target_pH`` (e.g. the IEP), by brentq.

    The surface pH rises monotonically with t. Returns 0.0 if the surface is already at or above
    ``target_pH`` at t = 0, and None if it is not reached within ``t_max_s``.
    """
    from scipy.optimize import brentq

    target = _finite_number("target_pH", target_pH, "finite pH", lambda v: True)
    t_max = _finite_number("t_max_s", t_max_s, "finite > 0 (s)", lambda v: v > 0.0)

    def g(s):  # s = sqrt(t): the excess is linear in s, so g is smooth in s
        return float(surface_ph(conditions, s * s)) - target

    if g(0.0) >= 0.0:
        return 0.0
    s_max = math.sqrt(t_max)
    if g(s_max) < 0.0:
        return None
    s = brentq(g, 0.0, s_max, xtol=1e-12 * s_max, rtol=4 * np.finfo(float).eps, maxiter=200)
    return s * s


def ph_range(conditions: CathodeConditions, t_s, x_max_m=None):
    """(pH_min, pH_max) reachable over 0 <= x <= x_max_m and 0 <= t' <= t_s.

    The base excess decreases with x and grows with t, and pH grows with the excess in both closures,
    so pH_max is the surface pH at t_s and pH_min the pH at x_max_m at t_s (the bulk pH0 when
    ``x_max_m`` is None, i.e. an unbounded domain). Floats.
    """
    t = float(_nonneg_array("t_s", t_s))
    ph_max = float(surface_ph(conditions, t))
    if x_max_m is None:
        ph_min = float(surface_ph(conditions, 0.0))  # Delta = 0: the bulk
    else:
        ph_min = float(local_state(conditions, float(_nonneg_array("x_max_m", x_max_m)), t).pH)
    return min(ph_min, ph_max), max(ph_min, ph_max)
