"""The timestep: the smallest of every stiff time scale a scene contains.

Each limit is a time scale of the scene divided by how finely it must be
resolved. Only what the scene has is considered (no capillary limit when dry,
no viscous limit without viscosity), and the one that wins is named in the
deck header and in run.json, so a user sees why a run takes the steps it takes.

- rayleigh: `timestep_fraction` x Rayleigh time of the smallest particle,
  the usual DEM stability bound of the elastic wave;
- hertz: `steps_per_collision` steps (default 10) per Hertz collision of the
  smallest particles at the collision speed of the scene (free fall over one
  large diameter plus the wall speed): resolves the largest expected overlap;
- capillary: 20 steps per period of the bridge "spring" |dF/dS| at contact
  acting on the reduced mass of each bridged pair. A collision is half an
  oscillation, so both ask for 20 steps per period: velocity Verlet then
  errs by (omega dt)^2 / 24 < 0.5 % in frequency, far inside its T/pi bound;
- viscous: the explicit dashpot of the viscous bridge force, 6 pi mu R*^2 /
  s_min, stays well inside its stability bound (dt < 0.2 m / c).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

G = 9.81
CAPILLARY_STEPS_PER_PERIOD = 20
VISCOUS_SAFETY = 0.2


@dataclass(frozen=True)
class Limit:
    name: str
    dt: float        # s
    why: str


def rayleigh_time(radius: float, density: float, youngs: float, poisson: float) -> float:
    """Rayleigh wave time of a sphere: pi R sqrt(rho/G_shear) / (0.1631 nu + 0.8766)."""
    shear = youngs / (2.0 * (1.0 + poisson))
    return math.pi * radius * math.sqrt(density / shear) / (0.1631 * poisson + 0.8766)


def _effective(r1, m1, r2, m2, youngs, poisson):
    e_star = youngs / (2.0 * (1.0 - poisson ** 2))
    return r1 * r2 / (r1 + r2), m1 * m2 / (m1 + m2), e_star


def hertz_collision_time(r1, m1, r2, m2, youngs, poisson, speed) -> float:
    """Duration of an elastic Hertz collision: 2.87 (m*^2 / (R* E*^2 v))^(1/5)."""
    r_star, m_star, e_star = _effective(r1, m1, r2, m2, youngs, poisson)
    return 2.87 * (m_star ** 2 / (r_star * e_star ** 2 * speed)) ** 0.2


def hertz_max_overlap(r1, m1, r2, m2, youngs, poisson, speed) -> float:
    """Peak overlap of that collision: (15 m* v^2 / (16 E* sqrt(R*)))^(2/5)."""
    r_star, m_star, e_star = _effective(r1, m1, r2, m2, youngs, poisson)
    return (15.0 * m_star * speed ** 2 / (16.0 * e_star * math.sqrt(r_star))) ** 0.4


def hertz_static_overlap(r1, r2, youngs, poisson, force) -> float:
    """Overlap at which the Hertz repulsion balances a steady pull: (3 F / (4 E* sqrt R*))^(2/3)."""
    r_star = r1 * r2 / (r1 + r2)
    e_star = youngs / (2.0 * (1.0 - poisson ** 2))
    return (3.0 * force / (4.0 * e_star * math.sqrt(r_star))) ** (2.0 / 3.0)


def collision_speed(r_large: float, omega: float, drum_radius: float) -> float:
    """Typical largest impact speed in a turning bed: fall over one large diameter + wall speed."""
    return math.sqrt(2.0 * G * 2.0 * r_large) + omega * drum_radius


def limits(particles, youngs, poisson, timestep_fraction, steps_per_collision, speed,
           bridges=(), viscosity=0.0, viscous_min_gap=0.0) -> list[Limit]:
    """particles: [(type, r_min, density)]; bridges: [(type_i, type_j, BridgeLaw)]."""
    mass = {t: density * 4.0 / 3.0 * math.pi * r ** 3 for t, r, density in particles}
    rad = {t: r for t, r, _ in particles}
    out = []
    t_r, t_min = min((rayleigh_time(r, d, youngs, poisson), t) for t, r, d in particles)
    out.append(Limit("rayleigh", timestep_fraction * t_r,
                     f"{timestep_fraction:g} x Rayleigh time {t_r:.4g} s of type {t_min} "
                     f"(r = {rad[t_min] * 1e3:.4g} mm, E = {youngs:.3g} Pa)"))
    t_c, ts = min((hertz_collision_time(rad[a], mass[a], rad[b], mass[b], youngs, poisson, speed), (a, b))
                  for a in rad for b in rad if a <= b)
    out.append(Limit("hertz", t_c / steps_per_collision,
                     f"{steps_per_collision:g} steps per Hertz collision {t_c:.4g} s of types "
                     f"{ts[0]}-{ts[1]} at {speed:.3g} m/s"))
    if bridges:
        cands = []
        for i, j, law in bridges:
            m_red = mass[i] * mass[j] / (mass[i] + mass[j])
            k = 0.5 * math.sqrt(law.R_eff / law.volume)
            stiffness = 2.1 * k * law.contact_force              # |dF/dS| at S = 0
            period = 2.0 * math.pi * math.sqrt(m_red / stiffness)
            cands.append((period, (i, j)))
            if viscosity > 0.0:
                r_star = law.R_i * law.R_j / (law.R_i + law.R_j)
                damping = 6.0 * math.pi * viscosity * r_star ** 2 / viscous_min_gap
                out.append(Limit("viscous", VISCOUS_SAFETY * m_red / damping,
                                 f"{VISCOUS_SAFETY:g} x m/c of the viscous bridge force of types {i}-{j} "
                                 f"(c = {damping:.3g} kg/s at s_min = {viscous_min_gap * 1e6:.3g} um)"))
        period, tp = min(cands)
        out.append(Limit("capillary", period / CAPILLARY_STEPS_PER_PERIOD,
                         f"{CAPILLARY_STEPS_PER_PERIOD} steps per capillary period {period:.4g} s "
                         f"of types {tp[0]}-{tp[1]}"))
    # several viscous candidates: keep the tightest only
    visc = [lim for lim in out if lim.name == "viscous"]
    if len(visc) > 1:
        keep = min(visc, key=lambda lim: lim.dt)
        out = [lim for lim in out if lim.name != "viscous" or lim is keep]
    return out


def choose(lims: list[Limit]) -> Limit:
    return min(lims, key=lambda lim: lim.dt)
