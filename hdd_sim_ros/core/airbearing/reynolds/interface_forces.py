"""Interfacial pressures between slider and disk at nanometre spacing (reference 2.2.6).

Local pressures (Pa) as functions of the local gap h (m); the sign convention is
**positive = pushing the slider away from the disk** (like the air-bearing pressure):

* intermolecular (reference eq. 2.25, per unit area):
  p_imf = -A / (6 pi h^3) + B / (45 pi h^9)
  with the Hamaker constants A (J) and B (J m^6); attractive for h > (2B/(15A))^(1/6).
* electrostatic (reference eq. 2.26, per unit area): p_el = -eps0 kappa V^2 / (2 h^2),
  always attractive.
* asperity contact: Greenwood & Williamson (1966) with Gaussian summit heights of standard
  deviation sigma, density eta (1/m^2), summit radius R, each summit a Hertz contact
  (reference eq. 2.27, f = 4/3 E' R^(1/2) w^(3/2)); summed over the summit heights
  p_c = 4/3 eta E' sqrt(R) sigma^(3/2) F_{3/2}(h / sigma), where
  F_n(t) = int_t^inf (s - t)^n phi(s) ds, phi the standard normal density.

F_n is evaluated in closed form through the parabolic cylinder function,
F_n(t) = Gamma(n + 1) / sqrt(2 pi) * exp(-t^2/4) * D_{-n-1}(t)
(from the integral representation of D, Abramowitz & Stegun 19.5.3 / DLMF 12.5.1), with
dF_n/dt = -n F_{n-1}(t); far inside contact (t < -8) by Gauss-Hermite quadrature, where
the integrand is smooth.

The integrated forces of eqs. 2.25/2.26 are these pressures summed over the ABS grid by the
solver. Gaps below ``min_gap_m`` are clamped for the 1/h^n laws (they diverge at h = 0).

* default contact (:class:`PenaltyContact`, when the design's asperity contact is off): a
  stiff penalty on the penetration ``delta = h_floor - h`` below the gap floor of the
  film (:mod:`.gap_floor`), C1 through a quadratic onset of width ``d``::

      p = k delta^2 / (2 d)   (0 < delta < d),     p = k (delta - d/2)   (delta >= d)

  with the potential ``U(delta)`` (J/m^2, p = dU/d delta = -dU/dh) of
  :meth:`PenaltyContact.energy_j_m2`. The stiffness ``k`` (Pa/m) is the elastic half-space
  estimate of a contact patch (Johnson 1985, Contact Mechanics, section 3.4: uniform
  pressure p on a circle of radius a indents by 16 p a / (3 pi E*) on average, so
  k = 3 pi E* / (16 a)); E* = 70 GPa (AlTiC on a glass or Al-Mg substrate, 1/E* =
  (1 - nu1^2)/E1 + (1 - nu2^2)/E2) and a = 5 um give 8.2e15 Pa/m: 10 mN on a 10 um
  patch then penetrates ~4 nm.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import special

VACUUM_PERMITTIVITY_F_M = 8.8541878128e-12
"""eps0 (F/m), CODATA 2018. Not in hdd_sim_ros.units (defined here; reported to the lead)."""

_T_QUADRATURE = -8.0
_T_NONE = 38.0
"""Above t = 38 no summit reaches the other surface in double precision (phi(38) ~ 1e-314):
F_n is 0 there. (scipy's pbdv returns NaN for t above a few thousand, i.e. over deep etches.)"""
_GH_X, _GH_W = np.polynomial.hermite_e.hermegauss(80)      # probabilists' Hermite, weight e^{-x^2/2}
_GH_W = _GH_W / math.sqrt(2.0 * math.pi)


def gw_integral(n: float, t) -> np.ndarray:
    """Greenwood-Williamson F_n(t) = int_t^inf (s - t)^n phi(s) ds, vectorized over t.

    Parameters
    ----------
    n : order (> -1), 3/2 for Hertz summits, 1/2 for its derivative, 1 for contact area
    t : ndarray, separation over sigma (dimensionless)
    """
    t = np.asarray(t, dtype=float)
    out = np.empty(t.shape)
    far = t < _T_QUADRATURE
    none = t > _T_NONE
    out[none] = 0.0
    near = ~far & ~none
    if near.any():
        tn = t[near]
        d, _ = special.pbdv(-n - 1.0, tn)
        out[near] = special.gamma(n + 1.0) / math.sqrt(2.0 * math.pi) * np.exp(-0.25 * tn * tn) * d
    if far.any():
        s = _GH_X[None, :] - t[far][:, None]
        out[far] = np.sum(_GH_W * np.where(s > 0, s, 0.0) ** n, axis=1)
    return out


HALF_SPACE_MEAN_INDENTATION = 16.0 / (3.0 * math.pi)
"""Mean indentation of an elastic half-space under a uniform pressure p on a circle of radius
a, per p a / E* (Johnson 1985, Contact Mechanics, section 3.4)."""
CONTACT_MODULUS_PA = 70.0e9
"""E* of an AlTiC slider (E 380 GPa, nu 0.22) on a glass or Al-Mg disk substrate (~70-80 GPa,
nu 0.25-0.33): 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2 ~ 1/(70 GPa)."""
CONTACT_PATCH_RADIUS_M = 5.0e-6
"""Radius of the trailing-edge contact patch the default stiffness is estimated for."""
CONTACT_STIFFNESS_PA_M = CONTACT_MODULUS_PA / (HALF_SPACE_MEAN_INDENTATION * CONTACT_PATCH_RADIUS_M)
"""Default penalty stiffness (Pa/m): k = 3 pi E* / (16 a) = 8.2e15 Pa/m (module docstring)."""
CONTACT_FLOOR_M = 0.25e-9
"""Default gap below which the penalty acts (m): the film's gap floor (:mod:`.gap_floor`)."""
CONTACT_ONSET_M = 0.1e-9
"""Default width of the quadratic onset of the penalty (m): force and stiffness continuous."""


def _positive(name, value, allow_zero=False):
    if not (isinstance(value, (int, float)) and math.isfinite(value)) or value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"interface_forces.{name}: must be a {'non-negative' if allow_zero else 'positive'} "
                         f"number, got {value!r}")


@dataclass(frozen=True)
class InterfaceForces:
    """Switches and parameters of the interfacial pressures (SI).

    Parameters
    ----------
    intermolecular : include eq. 2.25
    hamaker_a_j, hamaker_b_jm6 : Hamaker constants A (J), B (J m^6); reference: ~1e-19, ~1e-76
    electrostatic : include eq. 2.26
    voltage_v : slider-disk potential difference (V)
    dielectric_constant : kappa_e of the air (-), 1.0 by default
    contact : include Greenwood-Williamson asperity contact
    asperity_sigma_m : standard deviation of summit heights (m)
    asperity_density_per_m2 : summit density eta (1/m^2)
    asperity_radius_m : summit radius R (m)
    composite_modulus_pa : E' with 1/E' = (1-nu1^2)/E1 + (1-nu2^2)/E2 (Pa)
    min_gap_m : the 1/h^n laws use max(h, min_gap_m) (m)
    """

    intermolecular: bool = False
    hamaker_a_j: float = 1.0e-19
    hamaker_b_jm6: float = 1.0e-76
    electrostatic: bool = False
    voltage_v: float = 0.0
    dielectric_constant: float = 1.0
    contact: bool = False
    asperity_sigma_m: float = 3.0e-10
    asperity_density_per_m2: float = 1.0e12
    asperity_radius_m: float = 1.0e-8
    composite_modulus_pa: float = 1.0e10
    min_gap_m: float = 1.0e-10

    def __post_init__(self):
        for name in ("intermolecular", "electrostatic", "contact"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"interface_forces.{name}: must be true or false, got {getattr(self, name)!r}")
        _positive("hamaker_a_j", self.hamaker_a_j, allow_zero=True)
        _positive("hamaker_b_jm6", self.hamaker_b_jm6, allow_zero=True)
        if not (isinstance(self.voltage_v, (int, float)) and math.isfinite(self.voltage_v)):
            raise ValueError(f"interface_forces.voltage_v: must be a finite number, got {self.voltage_v!r}")
        _positive("dielectric_constant", self.dielectric_constant)
        for name in ("asperity_sigma_m", "asperity_radius_m", "composite_modulus_pa", "min_gap_m"):
            _positive(name, getattr(self, name))
        _positive("asperity_density_per_m2", self.asperity_density_per_m2, allow_zero=True)

    @property
    def any(self) -> bool:
        """True if any interfacial pressure is switched on."""
        return self.intermolecular or self.electrostatic or self.contact

    def contact_prefactor_pa(self) -> float:
        """4/3 eta E' sqrt(R) sigma^(3/2) (Pa): p_c = prefactor * F_{3/2}(h/sigma)."""
        return (4.0 / 3.0 * self.asperity_density_per_m2 * self.composite_modulus_pa
                * math.sqrt(self.asperity_radius_m) * self.asperity_sigma_m ** 1.5)

    def components_pa(self, gap_m) -> dict:
        """Each enabled pressure (Pa) at the gaps ``gap_m`` (m, any shape), keyed by name."""
        h = np.asarray(gap_m, dtype=float)
        hc = np.maximum(h, self.min_gap_m)
        out = {}
        if self.intermolecular:
            out["intermolecular"] = (-self.hamaker_a_j / (6 * math.pi * hc ** 3)
                                     + self.hamaker_b_jm6 / (45 * math.pi * hc ** 9))
        if self.electrostatic:
            out["electrostatic"] = (-VACUUM_PERMITTIVITY_F_M * self.dielectric_constant * self.voltage_v ** 2
                                    / (2 * hc ** 2))
        if self.contact:
            out["contact"] = self.contact_prefactor_pa() * gw_integral(1.5, h / self.asperity_sigma_m)
        return out

    def pressure_pa(self, gap_m) -> np.ndarray:
        """Total interfacial pressure (Pa, + = away from the disk) at gaps ``gap_m`` (m)."""
        h = np.asarray(gap_m, dtype=float)
        total = np.zeros(h.shape)
        for p in self.components_pa(h).values():
            total = total + p
        return total

    def contact_pa(self, gap_m) -> np.ndarray:
        """The asperity contact part of ``pressure_pa`` (Pa; zeros if contact is off)."""
        h = np.asarray(gap_m, dtype=float)
        if not self.contact:
            return np.zeros(h.shape)
        return self.contact_prefactor_pa() * gw_integral(1.5, h / self.asperity_sigma_m)

    def dpressure_dgap(self, gap_m) -> np.ndarray:
        """d(pressure_pa)/d(gap) (Pa/m), analytic; 0 for the clamped 1/h^n laws below min_gap_m."""
        h = np.asarray(gap_m, dtype=float)
        hc = np.maximum(h, self.min_gap_m)
        free = h > self.min_gap_m
        total = np.zeros(h.shape)
        if self.intermolecular:
            total += np.where(free, self.hamaker_a_j / (2 * math.pi * hc ** 4)
                              - self.hamaker_b_jm6 / (5 * math.pi * hc ** 10), 0.0)
        if self.electrostatic:
            total += np.where(free, VACUUM_PERMITTIVITY_F_M * self.dielectric_constant * self.voltage_v ** 2
                              / hc ** 3, 0.0)
        if self.contact:
            s = self.asperity_sigma_m
            total += -1.5 * self.contact_prefactor_pa() / s * gw_integral(0.5, h / s)
        return total


@dataclass(frozen=True)
class PenaltyContact:
    """The stiff default contact law below the gap floor (module docstring), SI.

    stiffness_pa_m : k, contact pressure per penetration (Pa/m), > 0
    floor_m : the gap at which contact begins (m), > 0: the film's gap floor
    onset_m : width d of the quadratic onset (m), > 0
    """

    stiffness_pa_m: float = CONTACT_STIFFNESS_PA_M
    floor_m: float = CONTACT_FLOOR_M
    onset_m: float = CONTACT_ONSET_M

    def __post_init__(self):
        for name in ("stiffness_pa_m", "floor_m", "onset_m"):
            _positive(f"contact.{name}", getattr(self, name))

    @classmethod
    def from_half_space(cls, composite_modulus_pa: float, patch_radius_m: float, **kw) -> "PenaltyContact":
        """The law with k = E* / (16 a / (3 pi)) of a patch of radius ``patch_radius_m`` on an
        elastic half-space of composite modulus ``composite_modulus_pa``."""
        _positive("contact.composite_modulus_pa", composite_modulus_pa)
        _positive("contact.patch_radius_m", patch_radius_m)
        return cls(composite_modulus_pa / (HALF_SPACE_MEAN_INDENTATION * patch_radius_m), **kw)

    def pressure_pa(self, gap_m) -> np.ndarray:
        """Contact pressure (Pa, pushes the slider away) at gaps ``gap_m`` (m, any shape)."""
        delta = self.floor_m - np.asarray(gap_m, dtype=float)
        d, k = self.onset_m, self.stiffness_pa_m
        return np.where(delta >= d, k * (delta - 0.5 * d), np.where(delta > 0, (0.5 * k / d) * delta * delta, 0.0))

    def dpressure_dgap(self, gap_m) -> np.ndarray:
        """d(pressure_pa)/d(gap) (Pa/m): -k delta/d in the onset, -k beyond, 0 above the floor."""
        delta = self.floor_m - np.asarray(gap_m, dtype=float)
        d, k = self.onset_m, self.stiffness_pa_m
        return np.where(delta >= d, -k, np.where(delta > 0, -(k / d) * delta, 0.0))

    def energy_j_m2(self, gap_m) -> np.ndarray:
        """Stored energy per unit area U (J/m^2), with pressure_pa = -dU/d(gap)."""
        delta = self.floor_m - np.asarray(gap_m, dtype=float)
        d, k = self.onset_m, self.stiffness_pa_m
        deep = k * (0.5 * delta * delta - 0.5 * d * delta + d * d / 6.0)
        return np.where(delta >= d, deep, np.where(delta > 0, (k / (6.0 * d)) * delta**3, 0.0))
