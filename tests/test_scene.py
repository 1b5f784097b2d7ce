"""Scene derivation, initial packing and rendered decks (no engine needed)."""
import math
import dataclasses
import re

import numpy as np
import pytest

from granmix import config, engines, packing, scene, timestep

from granmix.engines import lammps
from granmix.engines.lammps import deck


@pytest.fixture
def cfg(raw):
    """A 12 large-diameter drum grown to 3100 particles at full cohesion: the scenes the values
    below are derived for (small enough to pack the 4:1 case in a fast test)."""
    raw["profiles"]["default"].update(cohesion_rule="none", drum_diameter_in_large_d=12, min_particles=3100,
                                      affordable_particles=0)
    return config.parse(raw, "default")


def test_rayleigh_time_by_hand():
    # r = 0.38 mm, rho = 2500, E = 1e6, nu = 0.25: G = 4e5, sqrt(rho/G) = 0.0790569
    # T_R = pi * 0.38e-3 * 0.0790569 / (0.1631 * 0.25 + 0.8766) = 1.02879e-4 s
    assert timestep.rayleigh_time(0.38e-3, 2500, 1e6, 0.25) == pytest.approx(1.02879e-4, rel=1e-5)


def test_timestep_from_smallest_particle_and_rotation_from_froude(cfg):
    s = scene.derive(cfg, "4h")
    prof = cfg.profile
    r_min = 0.4e-3 * (1 - prof.size_spread)
    assert s.timestep == pytest.approx(prof.timestep_fraction * timestep.rayleigh_time(r_min, 2500, 1e6, 0.25))
    assert "type 1" in s.timestep_limit and "Rayleigh" in s.timestep_limit
    assert s.froude == pytest.approx(prof.froude)
    assert s.omega == pytest.approx(math.sqrt(prof.froude * 9.81 / s.drum_radius))
    assert s.rotate_steps % s.dump_every == 0 and s.settle_steps % s.dump_every == 0
    # the turning is a whole number of dump intervals: off by at most one of them
    assert s.revolutions == pytest.approx(prof.revolutions, abs=1.0 / prof.dumps_per_revolution)


def test_lighter_particle_sets_the_timestep_when_sizes_are_close(cfg):
    # 5a: acrylic 0.9 mm (1400) vs glass 1.0 mm (2500): r sqrt(rho) is smaller for acrylic
    s = scene.derive(cfg, "5a")
    assert "type 1" in s.timestep_limit


def test_drum_grows_to_hold_min_particles(raw):
    raw["profiles"]["default"].update(drum_diameter_in_large_d=12, min_particles=3100)
    cfg = config.parse(raw, "default")
    s = scene.derive(cfg, "4c")
    n = config.expected_count(s.drum_radius, cfg.cases["4c"], s.slab_depth, s.packing_fraction,
                             s.size_spread)
    assert n == pytest.approx(cfg.profile.min_particles, rel=1e-9)
    assert s.drum_radius > cfg.profile.drum_diameter_in_large_d * 1e-3
    s4a = scene.derive(cfg, "4a")                                 # already large enough
    assert s4a.drum_radius == pytest.approx(cfg.profile.drum_diameter_in_large_d * 1e-3)


def test_experiment_froude_used_when_profile_sets_none(raw):
    del raw["profiles"]["default"]["froude"]
    cfg = config.parse(raw, "default")
    s = scene.derive(cfg, "4c")
    assert s.froude == pytest.approx(cfg.experiment.froude)


@pytest.mark.parametrize("sim", ["3a", "4a", "4b", "4c", "5a"])
def test_initial_packing_is_segregated_equal_volume_and_overlap_free(cfg, sim):
    s = scene.derive(cfg, sim)
    pk = packing.build(s)
    v1, v2 = pk.solid_volume(1), pk.solid_volume(2)
    vmax = 4 / 3 * math.pi * (max(s.radius) * (1 + s.size_spread)) ** 3
    assert abs(v1 - v2) <= vmax                       # equal solid volumes, within one particle
    assert (v1 + v2) == pytest.approx(s.packing_fraction * 0.5 * math.pi * s.drum_radius ** 2
                                      * s.slab_depth, rel=0.02)
    assert np.all(pk.pos[pk.type == 1, 0] < 0) and np.all(pk.pos[pk.type == 2, 0] > 0)
    r = np.hypot(pk.pos[:, 0], pk.pos[:, 1])
    assert np.all(r + pk.radius < s.drum_radius)
    assert np.all((pk.pos[:, 2] > 0) & (pk.pos[:, 2] < s.slab_depth))
    # no overlaps, periodic in z: check neighbours on a coarse grid
    L = s.slab_depth
    p = pk.pos
    order = np.argsort(p[:, 1])
    cut = 2 * max(s.radius) * (1 + s.size_spread)
    for a in range(len(order)):
        i = order[a]
        b = a + 1
        while b < len(order) and p[order[b], 1] - p[i, 1] < cut:
            j = order[b]
            d = p[j] - p[i]
            d[2] -= L * round(d[2] / L)
            assert np.linalg.norm(d) >= pk.radius[i] + pk.radius[j], (i, j)
            b += 1


def _styled(raw, style, profile="default"):
    raw["profiles"][profile]["contact_style"] = style
    return config.parse(raw, profile)


@pytest.mark.parametrize("style", ["granmix", "granular"])
def test_dry_deck_has_no_capillary(raw, style):
    s = scene.derive(_styled(raw, style), "4b")
    text = deck.render_deck(s, plugin_path="/p.so").replace("# timestep", "")
    if style == "granular":
        assert "pair_style      granular\n" in text
        absent = ("table", "plugin", "granmix/bridge", "property/atom", "hybrid", "viscosity")
    else:             # the plugin's kernel, with contact slots and no bridge storage or arithmetic
        assert re.search(rf"^pair_style +granmix/contact {s.contact_slots}$", text, re.M)
        assert re.search(rf"^fix +contacts all property/atom i2_contact {s.contact_slots} d2_shear "
                         rf"{3 * s.contact_slots} ghost no$", text, re.M)
        absent = ("table", "granmix/bridge", "i2_bridge", "hybrid", "viscosity", "c_bridges", " bridge ")
    for word in absent:
        assert word not in text, word
    assert re.search(r"^# timestep .* Rayleigh time", deck.render_deck(s, plugin_path="/p.so"), re.M)


def test_wet_deck_uses_the_bridge_plugin(raw):
    cfg = _styled(raw, "granular")
    s = scene.derive(cfg, "4f")
    assert cfg.profile.capillary == "bridge"
    text = deck.render_deck(s, plugin_path="/p/granmix_bridge.so")
    assert 'plugin          load "/p/granmix_bridge.so"' in text
    assert re.search(rf"^fix +bridges all property/atom i2_bridge {s.max_bridges} ghost no$", text, re.M)
    m = re.search(r"^pair_style +hybrid/overlay granular granmix/bridge (\S+) (\d+) volume_radius (\S+)$",
                  text, re.M)
    assert m and float(m[1]) == pytest.approx(0.072) and int(m[2]) == s.max_bridges
    assert float(m[3]) == pytest.approx(1.0e-3)               # the paper's volume: of the largest particle
    assert "viscosity" not in m[0]                             # the paper avoided bridge viscosity
    coeffs = re.findall(r"^pair_coeff +(\d) (\d) granmix/bridge (\S+)$", text, re.M)
    # 4f: 20 / 60 deg, min-cosine rule for the mixed pair
    assert [(i, j, round(float(c), 6)) for i, j, c in coeffs] == [
        ("1", "1", round(math.cos(math.radians(20)), 6)), ("1", "2", 0.5), ("2", "2", 0.5)]
    assert "table" not in text.replace("# timestep", "")
    assert "c_bridges[1]" in text


def test_wet_deck_of_the_fused_kernel(raw):
    s = scene.derive(_styled(raw, "granmix"), "4f")
    text = deck.render_deck(s, plugin_path="/p/granmix_bridge.so")
    assert 'plugin          load "/p/granmix_bridge.so"' in text
    m = re.search(r"^pair_style +granmix/contact (\d+) bridge (\S+) volume_radius (\S+)$", text, re.M)
    assert m and int(m[1]) == s.contact_slots and float(m[2]) == pytest.approx(0.072)
    assert float(m[3]) == pytest.approx(1.0e-3)               # the paper's volume: of the largest particle
    # E e nu mu cos(theta) per type pair; 4f: 20 / 60 deg, min-cosine rule for the mixed pair
    coeffs = re.findall(r"^pair_coeff +(\d) (\d) (\S+) (\S+) (\S+) (\S+) (\S+)$", text, re.M)
    assert [(i, j, round(float(c), 6)) for i, j, *_, c in coeffs] == [
        ("1", "1", round(math.cos(math.radians(20)), 6)), ("1", "2", 0.5), ("2", "2", 0.5)]
    assert all((float(E), float(e), float(nu), float(mu)) == (1e6, 0.6, 0.25, 0.4) for _, _, E, e, nu, mu, _ in coeffs)
    assert "hybrid" not in text and "granmix/bridge" not in text and "c_bridges[1]" in text


@pytest.mark.parametrize("style", ["granmix", "granular"])
def test_no_viscous_force_without_viscosity(raw, style):
    raw["profiles"]["default"]["cohesion_rule"] = "none"    # full cohesion: the values below
    raw["liquids"]["water"]["viscosity_Pa_s"] = 0.0
    s = scene.derive(_styled(raw, style), "4f")
    text = deck.render_deck(s, plugin_path="/p.so")
    assert "viscosity" not in text
    assert ("granmix/bridge 0.072" if style == "granular" else " bridge 0.072 ") in text


def test_bridge_slots_cover_the_smallest_around_the_largest(cfg):
    # 4a: 1 mm around 0.25 mm: hexagonal cover of the R + r sphere, 25 % headroom
    s = scene.derive(cfg, "4d")
    big, small = 1.0e-3 * 1.05, 0.25e-3 * 0.95
    assert s.max_bridges == math.ceil(1.25 * 0.9069 * 4 * (big + small) ** 2 / small ** 2) + 4
    assert scene.derive(cfg, "3b").max_bridges < 30


def test_wet_deck_has_three_tabulated_bridges(raw, tmp_path):
    raw["profiles"]["default"]["capillary"] = "table"
    raw["profiles"]["default"]["contact_style"] = "granular"       # the table rides on pair granular
    s = scene.derive(config.parse(raw, "default"), "4e")
    counts = lammps.write(s, tmp_path)
    text = (tmp_path / "in.lammps").read_text()
    assert "pair_style      hybrid/overlay granular table linear" in text
    coeffs = re.findall(r"^pair_coeff\s+(\d) (\d) table capillary.table (CAP_\d_\d) ([0-9.e+-]+)$", text, re.M)
    assert [(i, j) for i, j, *_ in coeffs] == [("1", "1"), ("1", "2"), ("2", "2")]
    tables = (tmp_path / "capillary.table").read_text()
    for i, j, key, cut in coeffs:
        assert f"\n{key}\n" in tables
        law = next(b.law for b in s.bridges if (b.i, b.j) == (int(i), int(j)))
        assert float(cut) == pytest.approx(law.R_i + law.R_j + law.rupture_distance, rel=1e-9)
    # min-cosine rule: 4e has 20 / 60 deg, the mixed pair takes cos 60
    mixed = next(b.law for b in s.bridges if (b.i, b.j) == (1, 2))
    assert mixed.cos_theta == pytest.approx(0.5)
    data = (tmp_path / "data.init").read_text()
    assert f"{counts['n_particles']} atoms" in data


def test_cohesion_scale_multiplies_surface_tension(raw):
    raw["profiles"]["default"]["cohesion_rule"] = "none"    # full cohesion: the values below
    raw["profiles"]["default"]["cohesion_scale"] = 0.3
    s = scene.derive(config.parse(raw, "default"), "4i")
    assert s.gamma == pytest.approx(0.3 * 0.072)
    assert s.bridges[0].law.contact_force == pytest.approx(
        2 * math.pi * 0.75e-3 * 0.3 * 0.072 * math.cos(math.radians(20)))


def test_digest_changes_with_profile(raw):
    a = scene.derive(config.parse(raw, "default"), "4c").digest()
    b = scene.derive(config.parse(raw, "smoke"), "4c").digest()
    assert a != b


def test_digest_follows_what_reaches_the_engine(cfg, tmp_path, monkeypatch):
    """A sim reruns when its scene, the deck template or (when its deck loads it) the plugin
    changes. The dry case runs under contact_style granular here, whose deck loads no plugin."""
    lam = engines.get("lammps")
    dry = dataclasses.replace(scene.derive(cfg, "4c"), contact_style="granular")
    wet = scene.derive(cfg, "4i")
    names = lambda s: {p.name for p in lam.inputs(s)}
    assert "drum.lammps.j2" in names(dry) and "pair_granmix_bridge.cpp" in names(wet)
    assert not any(n.endswith((".cpp", ".h")) for n in names(dry))
    fake = tmp_path / "drum.lammps.j2"
    fake.write_text("deck v1")
    monkeypatch.setattr(lam, "inputs", lambda s: [fake])
    d1 = wet.digest()
    assert wet.digest() == d1 and dry.digest() != d1
    fake.write_text("deck v2")
    assert wet.digest() != d1


def test_lineage_is_the_digest_without_the_run_length(raw):
    """More revolutions: a new deck (digest) of the same lineage, which continues the shorter
    run; anything else (here the seed) is another lineage, which starts over."""
    base = scene.derive(config.parse(raw, "smoke"), "4i")
    raw["profiles"]["smoke"]["revolutions"] = 3.0
    longer = scene.derive(config.parse(raw, "smoke"), "4i")
    assert longer.rotate_steps > base.rotate_steps and longer.settle_steps == base.settle_steps
    assert longer.digest() != base.digest() and longer.lineage() == base.lineage()
    raw["profiles"]["smoke_longer"] = dict(raw["profiles"]["smoke"])    # another name, same physics
    renamed = scene.derive(config.parse(raw, "smoke_longer"), "4i")
    assert renamed.profile != longer.profile and renamed.lineage() == longer.lineage()
    raw["profiles"]["smoke"]["seed"] = 2
    other = scene.derive(config.parse(raw, "smoke"), "4i")
    assert other.lineage() != base.lineage()
