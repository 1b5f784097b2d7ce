"""Timestep limits against closed forms derived here, and the overlap checks at parse time."""
import math

import pytest

from granmix import config, scene, timestep
from granmix.capillary import BridgeLaw


def test_hertz_collision_time_and_overlap_by_hand():
    # two glass spheres r = 0.25 mm at 0.3 m/s, E = 1e6, nu = 0.25
    r, rho, E, nu, v = 0.25e-3, 2500.0, 1e6, 0.25, 0.3
    m = rho * 4 / 3 * math.pi * r ** 3                       # 1.63625e-7 kg
    m_s, r_s, e_s = m / 2, r / 2, E / (2 * (1 - nu ** 2))     # 8.18e-8, 1.25e-4, 5.3333e5
    t_c = 2.87 * (m_s ** 2 / (r_s * e_s ** 2 * v)) ** 0.2
    assert timestep.hertz_collision_time(r, m, r, m, E, nu, v) == pytest.approx(t_c, rel=1e-12)
    assert t_c == pytest.approx(1.6497e-4, rel=1e-3)   # (6.275e-22)^0.2 = 5.748e-5
    d = (15 * m_s * v ** 2 / (16 * e_s * math.sqrt(r_s))) ** 0.4
    assert timestep.hertz_max_overlap(r, m, r, m, E, nu, v) == pytest.approx(d, rel=1e-12)
    # energy check of the closed form: 1/2 m* v^2 = 8/15 E* sqrt(R*) d^(5/2)
    assert 0.5 * m_s * v ** 2 == pytest.approx(8 / 15 * e_s * math.sqrt(r_s) * d ** 2.5, rel=1e-9)


def test_static_overlap_balances_the_pull():
    r1, r2, E, nu, F = 0.25e-3, 1e-3, 1e6, 0.25, 1e-4
    d = timestep.hertz_static_overlap(r1, r2, E, nu, F)
    r_s, e_s = r1 * r2 / (r1 + r2), E / (2 * (1 - nu ** 2))
    assert 4 / 3 * e_s * math.sqrt(r_s) * d ** 1.5 == pytest.approx(F, rel=1e-9)


def test_capillary_limit_is_twenty_steps_per_bridge_period():
    law = BridgeLaw(0.25e-3, 0.25e-3, 0.072, math.cos(math.radians(20)))
    r, rho = 0.25e-3, 2500.0
    lims = timestep.limits([(1, r, rho), (2, r, rho)], 1e6, 0.25, 0.25, 10, 0.3, [(1, 1, law)])
    cap = next(lim for lim in lims if lim.name == "capillary")
    m = rho * 4 / 3 * math.pi * r ** 3
    k = 0.5 * math.sqrt(law.R_eff / law.volume)
    stiffness = 2.1 * k * law.contact_force                 # -dF/dS of Willett at S = 0
    assert cap.dt == pytest.approx(2 * math.pi * math.sqrt((m / 2) / stiffness) / 20, rel=1e-12)
    assert {lim.name for lim in lims} == {"rayleigh", "hertz", "capillary"}     # no viscosity: no limit


def test_every_limit_is_named_and_the_smallest_wins(raw):
    cfg = config.parse(raw, "default")
    for sim in cfg.sims():
        s = scene.derive(cfg, sim)
        assert s.timestep == pytest.approx(min(s.timestep_limits.values()))
        assert s.timestep_limit.split(":")[0] == min(s.timestep_limits, key=s.timestep_limits.get)
        wet = cfg.cases[sim].wet
        assert ("capillary" in s.timestep_limits) == wet and ("viscous" in s.timestep_limits) == (
            wet and s.capillary == "bridge" and cfg.profile.bridge_viscosity)


def test_a_stiff_capillary_scene_gets_its_timestep_from_the_bridge(raw):
    # 0.25 mm particles with 4x the surface tension: the bridge, not Rayleigh, sets dt
    raw["profiles"]["default"]["cohesion_rule"] = "none"    # full cohesion: the values below
    raw["profiles"]["default"]["cohesion_scale"] = 4.0
    raw["profiles"]["default"]["bridge_volume"] = "pair"     # the small fines-fines bridge: the stiff one
    s = scene.derive(config.parse(raw, "default"), "4g")
    assert s.timestep_limit.startswith("capillary")
    assert s.timestep_limits["capillary"] < s.timestep_limits["rayleigh"]


def test_too_soft_for_its_collisions_is_refused_before_running(raw):
    raw["profiles"]["default"]["youngs_modulus_Pa"] = 2.0e4
    with pytest.raises(config.ConfigError) as err:
        scene.derive(config.parse(raw, "default"), "4a")
    msg = str(err.value)
    assert msg.startswith("config.yaml: case 4a: profile default: youngs_modulus_Pa = 20000: collisions")
    assert "guards.max_overlap_fraction" in msg and "\n" not in msg


def test_a_bridge_that_squeezes_its_pair_is_refused(raw):
    raw["profiles"]["default"]["cohesion_rule"] = "none"    # full cohesion: the values below
    raw["profiles"]["default"]["cohesion_scale"] = 30.0
    with pytest.raises(config.ConfigError) as err:
        scene.derive(config.parse(raw, "default"), "4g")
    assert "the bridge of types 1-1 alone pulls them" in str(err.value)
