"""Li & McCarthy (2005) phase classifier: granular Bond numbers and Re1, Re2.

Stands alone (no other granmix import) so it can be used and tested as theory.
Inputs are SI: radii in m, densities in kg/m^3, wetting angles in rad.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, asdict

G = 9.81
TOL = 1e-12


def bond_number(gamma: float, Ri: float, Rj: float, rho_i: float, rho_j: float,
                th_i: float, th_j: float, g: float = G) -> float:
    """Bo_g,ij: max capillary force over the weight of the lighter particle."""
    Re = 2.0 * Ri * Rj / (Ri + Rj)
    cos_min = min(math.cos(th_i), math.cos(th_j))
    return 3.0 * gamma * Re * cos_min / (2.0 * g * min(Ri ** 3 * rho_i, Rj ** 3 * rho_j))


def re_closed_form(alpha: float, beta: float, lam: float) -> tuple[float, float]:
    """Re1, Re2 from alpha = rho1/rho2, beta = R1/R2 <= 1, lambda = cos th1 / cos th2."""
    ab3 = alpha * beta ** 3
    re1 = (beta + 1) / 2 * lam / min(lam, 1.0) * min(ab3, 1.0) / ab3
    re2 = (beta + 1) / (2 * beta) / min(lam, 1.0) * min(ab3, 1.0)
    return re1, re2


def phase_of(re1: float, re2: float) -> str:
    """M if both Re < 1, E if either > 1; exactly on the boundary otherwise."""
    if re1 > 1 + TOL or re2 > 1 + TOL:
        return "E"
    if re1 < 1 - TOL and re2 < 1 - TOL:
        return "M"
    return "boundary"


@dataclass(frozen=True)
class Classification:
    R1: float
    R2: float
    rho1: float
    rho2: float
    theta1: float
    theta2: float
    relabelled: bool
    alpha: float
    beta: float
    lam: float
    Bo11: float
    Bo22: float
    Bo12: float
    Re1: float
    Re2: float
    phase: str
    critical_Re: float

    def as_dict(self) -> dict:
        d = asdict(self)
        d["lambda"] = d.pop("lam")
        return d


def classify(R1: float, R2: float, rho1: float, rho2: float, theta1: float, theta2: float,
             gamma: float = 0.072, g: float = G) -> Classification:
    """Classify a binary wet pair; relabels so that particle 2 is the larger."""
    if not (0 <= theta1 < math.pi / 2 and 0 <= theta2 < math.pi / 2):
        raise ValueError("wetting angles must lie in [0, 90) degrees")
    if min(R1, R2, rho1, rho2, gamma) <= 0:
        raise ValueError("radii, densities and surface tension must be positive")
    relabelled = R1 > R2
    if relabelled:
        R1, R2, rho1, rho2, theta1, theta2 = R2, R1, rho2, rho1, theta2, theta1
    bo11 = bond_number(gamma, R1, R1, rho1, rho1, theta1, theta1, g)
    bo22 = bond_number(gamma, R2, R2, rho2, rho2, theta2, theta2, g)
    bo12 = bond_number(gamma, R1, R2, rho1, rho2, theta1, theta2, g)
    re1, re2 = bo11 / bo12, bo22 / bo12
    ph = phase_of(re1, re2)
    crit = max(re1, re2) if ph == "E" else min(re1, re2)
    return Classification(R1, R2, rho1, rho2, theta1, theta2, relabelled,
                          rho1 / rho2, R1 / R2, math.cos(theta1) / math.cos(theta2),
                          bo11, bo22, bo12, re1, re2, ph, crit)


def classify_case(case) -> Classification:
    """The classifier for a wet case of the config (SI particles, its liquid's surface tension)."""
    p1, p2 = case.particles
    return classify(p1.radius, p2.radius, p1.density, p2.density, p1.contact_angle, p2.contact_angle,
                    gamma=case.liquid.surface_tension)
