"""The older `gran/hertz/history` contact law, matched to the configured Hertz-Mindlin one.

pair granular (hertz/material, mindlin, coeff_restitution) is granmix's contact law.
gran/hertz/history is cheaper but has one global viscous constant gamma_n: its damping
force is m* gamma_n v_n sqrt(R* delta), so with x = delta / delta0, tau = t v / delta0,
delta0 = (m* v^2 / (Kn sqrt R*))^(2/5) a collision obeys

    x'' = -x^(3/2) - G sqrt(x) x',   G = gamma_n sqrt(R* delta0) delta0 / v,

and its restitution depends on G alone: one gamma_n fits the configured restitution for
one pair at one speed. It is matched for the smallest particles at the scene's collision
speed; for other sizes the restitution differs (G grows as R^2), which is why granmix uses
it only where sizes are close, and only after comparing it with pair granular.
"""
from __future__ import annotations

import math
from functools import lru_cache

from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def restitution_of_G(G: float) -> float:
    """Normal restitution of the dimensionless damped Hertz collision."""
    def rhs(_, y):
        x, u = y
        xp = max(x, 0.0)
        return [u, -xp ** 1.5 - G * math.sqrt(xp) * u]

    def back(_, y):
        return y[0]
    back.terminal, back.direction = True, -1
    sol = solve_ivp(rhs, (0.0, 100.0), [0.0, 1.0], events=back, rtol=1e-10, atol=1e-12, max_step=0.01,
                    first_step=1e-6)
    return -sol.y_events[0][0][1] if sol.t_events[0].size else 0.0


@lru_cache(maxsize=64)
def G_for_restitution(e: float) -> float:
    if not 0.0 < e < 1.0:
        raise ValueError(f"restitution {e} must be in (0, 1)")
    return brentq(lambda G: restitution_of_G(G) - e, 1e-6, 50.0, xtol=1e-10)


def hertz_history_constants(youngs: float, poisson: float, restitution: float, radius: float,
                            density: float, speed: float) -> dict:
    """Kn, Kt (pressure units), gamma_n, gamma_t (1 / (s m)) for two spheres of `radius`."""
    e_star = youngs / (2.0 * (1.0 - poisson ** 2))
    shear = youngs / (2.0 * (1.0 + poisson))
    g_star = shear / (2.0 * (2.0 - poisson))
    kn, kt = 4.0 / 3.0 * e_star, 8.0 * g_star
    r_star, m_star = radius / 2.0, density * 4.0 / 3.0 * math.pi * radius ** 3 / 2.0
    delta0 = (m_star * speed ** 2 / (kn * math.sqrt(r_star))) ** 0.4
    gamma_n = G_for_restitution(restitution) * speed / (math.sqrt(r_star * delta0) * delta0)
    return {"kn": kn, "kt": kt, "gamma_n": gamma_n, "gamma_t": 0.5 * gamma_n}
