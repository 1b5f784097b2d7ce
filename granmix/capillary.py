"""Pendular liquid bridge between two spheres: Willett force, Lian rupture.

One pair of particle types gets one `BridgeLaw`; the engines turn it into their own input (the
LAMMPS table model into a `pair_style table` section, engines/lammps/deck.py). SI throughout.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

BRIDGE_VOLUME_FRACTION = 1e-3   # of the larger particle's volume (spec section 4)


@dataclass(frozen=True)
class BridgeLaw:
    R_i: float
    R_j: float
    gamma: float          # N/m, already multiplied by any cohesion scale
    cos_theta: float      # of the pair, by the scene's wetting rule (min or mean cosine)
    volume_radius: float | None = None   # the bridge holds 0.1 % of a sphere of this radius
                                         # (the paper: the largest particle); None: the pair's larger

    @property
    def R_eff(self) -> float:
        """Harmonic mean radius 2 Ri Rj / (Ri + Rj), as in the Bond number."""
        return 2.0 * self.R_i * self.R_j / (self.R_i + self.R_j)

    @property
    def theta(self) -> float:
        return math.acos(self.cos_theta)

    @property
    def volume(self) -> float:
        r = self.volume_radius if self.volume_radius is not None else max(self.R_i, self.R_j)
        return BRIDGE_VOLUME_FRACTION * 4.0 / 3.0 * math.pi * r ** 3

    @property
    def rupture_distance(self) -> float:
        """Lian et al.: s_rup = (1 + theta/2) V^(1/3), theta in rad."""
        return (1.0 + 0.5 * self.theta) * self.volume ** (1.0 / 3.0)

    @property
    def contact_force(self) -> float:
        """F_c = 2 pi R gamma cos(theta): the force at contact and in overlap."""
        return 2.0 * math.pi * self.R_eff * self.gamma * self.cos_theta

    def force(self, S) -> np.ndarray:
        """Attractive force magnitude at surface separation S (m); 0 beyond rupture."""
        S = np.asarray(S, dtype=float)
        Sp = 0.5 * np.clip(S, 0.0, None) * math.sqrt(self.R_eff / self.volume)
        F = self.contact_force / (1.0 + 2.1 * Sp + 10.0 * Sp ** 2)
        return np.where(S > self.rupture_distance, 0.0, F)

    def rupture_work(self) -> float:
        """Work the bridge does from contact to rupture (closed form of the integral)."""
        k = 0.5 * math.sqrt(self.R_eff / self.volume)
        # integral of 1/(1 + 2.1 k S + 10 k^2 S^2) dS; discriminant 2.1^2 - 40 < 0
        a, b, c = 10.0 * k * k, 2.1 * k, 1.0
        q = math.sqrt(4 * a * c - b * b)
        prim = lambda s: 2.0 / q * math.atan((2 * a * s + b) / q)  # noqa: E731
        return self.contact_force * (prim(self.rupture_distance) - prim(0.0))
