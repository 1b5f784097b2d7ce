"""A deck holds only the physics its case calls for (rendered decks, no engine)."""
import re

import pytest

from granmix import config, scene

from granmix.engines.lammps import deck


@pytest.fixture
def cfg(raw):
    """The reference kernel's decks (pair granular, overlay granmix/bridge, the table); the
    default kernel's own (granmix/contact) are checked where named."""
    raw["profiles"]["default"]["contact_style"] = "granular"
    return config.parse(raw, "default")


def _render(cfg, sim, resume=False):
    return deck.render_deck(scene.derive(cfg, sim), cutoffs={}, plugin_path="/p/granmix_bridge.so",
                            resume=resume)


def _commands(text):
    return [ln.split()[0] for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]


def _ids(text, command):
    return sorted(ln.split()[1] for ln in text.splitlines() if ln.startswith(command + " "))


@pytest.mark.parametrize("style", ["granular", "granmix"])
def test_dry_deck_loads_nothing_capillary(raw, style):
    raw["profiles"]["default"]["contact_style"] = style
    cfg = config.parse(raw, "default")
    for sim in ("3a", "4a", "4b", "4c", "5a"):
        text = _render(cfg, sim)
        # granmix/contact lives in the plugin: loaded, with its contact state, never a bridge
        assert ("plugin" in _commands(text)) == (style == "granmix")
        absent = ("granmix/bridge", "table", "hybrid", "viscosity", "i2_bridge", " bridge ") + (
            ("property/atom",) if style == "granular" else ())
        for word in absent:
            assert word not in text, (sim, word)
        assert _ids(text, "compute") == ["g_dmin1", "g_dmin2", "g_pairs1", "g_pairs2", "g_sum"]


def test_no_rolling_resistance_no_wall_bridges_one_dump(cfg):
    for sim in ("4a", "4d", "5b"):
        text = _render(cfg, sim)
        assert "rolling" not in text and "twisting" not in text            # not configured
        wall = [ln for ln in text.splitlines() if ln.startswith("fix             wall ")]
        assert len(wall) == 1 and "granmix" not in wall[0]                  # hydrophobic drum
        assert _ids(text, "dump") == ["frames"]
        assert text.count("thermo_style") == 1


def test_wet_deck_has_only_its_own_computes(cfg):
    text = _render(cfg, "4d")
    assert _ids(text, "compute") == ["bridges", "g_dmin1", "g_dmin2", "g_pairs1", "g_pairs2", "g_sum"]
    assert _commands(text).count("plugin") == 1


def test_one_wetting_angle_collapses_to_one_coefficient(cfg):
    same = _render(cfg, "4g")          # 20 / 20 deg: all three pairs alike
    assert re.findall(r"^pair_coeff +(\S+) (\S+) granmix/bridge", same, re.M) == [("*", "*")]
    mixed = _render(cfg, "4d")         # 20 / 60 deg: three distinct pairs
    assert re.findall(r"^pair_coeff +(\S+) (\S+) granmix/bridge", mixed, re.M) == [
        ("1", "1"), ("1", "2"), ("2", "2")]


def test_identical_components_share_one_contact_law(cfg):
    text = _render(cfg, "3a")          # two labels of one glass bead
    assert re.findall(r"^pair_coeff .*$", text, re.M) == [
        f"pair_coeff      * * {deck.contact_args(scene.derive(cfg, '3a'), cfg.contact.friction)}"]


def test_viscous_force_only_when_switched_on_and_with_viscosity(raw):
    """The paper avoided liquid-bridge viscosity: the Nase force is a switch, off by default."""
    default = _render(config.parse(raw, "default"), "4d")
    assert "viscosity" not in default.split("pair_style")[1].split("\n")[0]
    assert "viscous" not in default.split("# limits considered")[1][:200]
    raw["profiles"]["default"]["bridge_viscosity"] = True
    wet = _render(config.parse(raw, "default"), "4d")
    assert " viscosity 0.001 " in wet
    raw["liquids"]["water"]["viscosity_Pa_s"] = 0.0            # a switch that would switch nothing on
    with pytest.raises(config.ConfigError, match=r"^config.yaml: case 3b: liquid water: viscosity_Pa_s = 0 under "
                       r"profile default's bridge_viscosity: true: no viscous force would act"):
        config.parse(raw, "default")
    raw["profiles"]["default"]["bridge_viscosity"] = False
    dry_liquid = _render(config.parse(raw, "default"), "4d")
    assert "viscosity" not in dry_liquid and "viscous" not in dry_liquid.split("# limits considered")[1][:200]


def test_guards_and_checkpoints_are_in_every_deck(cfg):
    for sim in ("3a", "4d"):
        s = scene.derive(cfg, sim)
        text = _render(cfg, sim)
        halts = _ids(text, "fix")
        assert {"guard_nonfinite_state", "guard_kinetic_energy_blowup", "guard_overlap_type1",
                "guard_overlap_type2"} <= set(halts)
        assert re.search(rf"^restart +{s.checkpoint_every} checkpoint.a checkpoint.b$", text, re.M)
        # every check's overlap measures, appended (a resume continues the trace, never overwrites it)
        assert re.search(rf"^fix +guard_trace all ave/time {s.guard_every} 1 {s.guard_every} v_g_overlap1 "
                         r"v_g_overlap2 append guard_trace.txt$", text, re.M)
        assert "thermo_modify   lost error" in text
        assert re.search(r"^# timestep \S+ s, set by \w+: ", text, re.M)
        assert "# limits considered: rayleigh" in text


def test_resume_deck_continues_instead_of_restarting(cfg):
    for sim in ("4b", "4d"):
        s = scene.derive(cfg, sim)
        text = _render(cfg, sim, resume=True)
        assert "read_restart    ${checkpoint}" in text and "read_data" not in text
        assert "divider" not in text                              # no second settling
        assert f"run             {s.settle_steps + s.rotate_steps} upto" in text
        assert "dump_modify     frames sort id time yes units yes append yes" in text
        assert "append guard_trace.txt" in text
        if s.capillary == "bridge":                               # the partner lists come back
            lines = text.splitlines()
            assert lines.index(next(l for l in lines if l.startswith("plugin"))) < \
                lines.index(next(l for l in lines if l.startswith("read_restart"))) < \
                lines.index(next(l for l in lines if l.startswith("fix             bridges")))


def test_hertz_history_deck_uses_the_old_style_everywhere(raw):
    raw["profiles"]["default"]["contact_style"] = "hertz_history"
    raw["cases"] = {"3a": raw["cases"]["3a"], "3b": raw["cases"]["3b"]}
    for study in config.STUDIES:
        raw.pop(study, None)                        # their pairs name cases this config drops
    cfg = config.parse(raw, "default")
    text = _render(cfg, "3a")
    assert re.search(r"^pair_style +gran/hertz/history \S+ \S+ \S+ \S+ 0.4 1$", text, re.M)
    assert re.search(r"^fix +wall all wall/gran/region hertz/history .* 0.6 1 region drum$", text, re.M)
    assert "granular" not in text and "hertz/material" not in text
    with pytest.raises(config.ConfigError, match="case 3b: .*contact_style = 'hertz_history': only dry cases"):
        scene.derive(cfg, "3b")


def test_granmix_contact_style_deck_has_one_pair_style_and_its_state(raw):
    """contact_style granmix: one pair style for contact and bridge, the per-atom state it
    keeps (partners and tangential displacements) declared in the fresh and the resume deck,
    no bridge keyword, bridge fix or bridge compute in a dry deck; the table is refused."""
    raw["profiles"]["default"]["contact_style"] = "granmix"
    cfg = config.parse(raw, "default")
    for sim, wet in (("4c", False), ("4i", True)):
        s = scene.derive(cfg, sim)
        assert s.contact_slots == config.max_bridges_per_particle(s.radius, s.size_spread)
        for resume in (False, True):
            text = _render(cfg, sim, resume)
            cmds = _commands(text)
            assert f"fix             contacts all property/atom i2_contact {s.contact_slots} d2_shear " \
                   f"{3 * s.contact_slots} ghost no" in text
            assert "i2_bridge" not in text and "granular" not in cmds and "hybrid" not in text
            assert ("read_restart" in cmds) == resume and cmds.index("plugin") < cmds.index(
                "read_restart" if resume else "pair_coeff")
            assert ("pair_style" in cmds) == (not resume)      # a restart keeps the style and settings
            coeffs = re.findall(r"^pair_coeff +(\d) (\d) (.*)$", text, re.M)
            assert [(i, j) for i, j, _ in coeffs] == [("1", "1"), ("1", "2"), ("2", "2")]
            assert all(len(c.split()) == (5 if wet else 4) for _, _, c in coeffs)
            assert ("compute         bridges all pair granmix/contact" in text) == wet
            # its drum wall: fix granmix/drum (same ID in both decks, so a restart brings its
            # history back), at rest until the bed has settled, then turning at omega
            wall = re.search(r"^fix +wall all granmix/drum (.*)$", text, re.M).group(1).split()
            assert [float(w) for w in wall[:5]] == pytest.approx(
                [s.drum_radius, s.youngs_modulus, s.restitution, s.poisson, s.wall_friction], rel=1e-5)
            assert wall[5] == "rotate" and float(wall[6]) == pytest.approx(s.omega, rel=1e-9)
            assert float(wall[7]) == pytest.approx(s.settle_time, rel=1e-9)
            assert "region" not in cmds and "wall/gran/region" not in text
        fresh = _render(cfg, sim)
        style = re.search(r"^pair_style +granmix/contact (.*)$", fresh, re.M).group(1).split()
        assert style[0] == str(s.contact_slots) and ("bridge" in style) == wet
    raw["profiles"]["default"]["capillary"] = "table"
    with pytest.raises(config.ConfigError, match="case 4i: .*contact_style = 'granmix': granmix/contact computes its bridges"):
        scene.derive(config.parse(raw, "default"), "4i")


def test_multi_rank_deck_tiles_by_rcb_serial_deck_does_not(raw, cfg):
    for resume in (False, True):
        text = _render(cfg, "4i", resume)
        assert "comm_style" not in _commands(text) and "balance" not in _commands(text)
    raw["profiles"]["default"]["mpi_ranks"] = 2
    cfg2 = config.parse(raw, "default")
    s = scene.derive(cfg2, "4i")
    assert s.mpi_ranks == 2
    for resume in (False, True):
        text = _render(cfg2, "4i", resume)
        cmds = _commands(text)
        # tiled before the box exists, one RCB split once the atoms are in, then every dump
        assert cmds.index("comm_style") < cmds.index("read_restart" if resume else "read_data") < cmds.index("balance")
        assert re.search(r"^comm_style +tiled\b", text, re.M)
        assert re.search(r"^balance +1.1 rcb$", text, re.M)
        assert re.search(rf"^fix +balance_rcb all balance {s.dump_every} 1.1 rcb$", text, re.M)


def test_resume_deck_states_the_dry_pair_style_again(cfg):
    """A restart keeps `pair granular` with a zero cutoff: the resume deck must state the style
    (tests/test_faults.py checks the forces of a resumed run against the uninterrupted one)."""
    for sim in ("4c", "3a"):
        fresh, resumed = _render(cfg, sim), _render(cfg, sim, resume=True)
        style = [ln for ln in fresh.splitlines() if ln.startswith("pair_style")]
        assert style and style == [ln for ln in resumed.splitlines() if ln.startswith("pair_style")]


def test_renderer_refuses_line_breaks_and_quotes_paths(cfg):
    """Second wall behind config validation: a value with a newline never reaches a deck (it
    would start a new LAMMPS command); the plugin path is one quoted word, spaces and all."""
    s = scene.derive(cfg, "4i")
    s.profile = "x\nshell touch /tmp/granmix-injected"
    with pytest.raises(deck.DeckError, match="line break"):
        deck.render_deck(s, cutoffs={}, plugin_path="/p/granmix_bridge.so")
    s.profile = "default"
    text = deck.render_deck(s, cutoffs={}, plugin_path="/my checkout/granmix_bridge.so")
    assert 'plugin          load "/my checkout/granmix_bridge.so"' in text
    with pytest.raises(deck.DeckError, match="cannot be quoted"):
        deck.render_deck(s, cutoffs={}, plugin_path='/a"b/granmix_bridge.so')


def test_bridge_volume_is_the_papers_one_constant_volume_unless_switched(raw):
    """The paper: every bridge holds 0.1 % of the volume of the largest particle. A 4:1
    fines-fines bridge then holds 64x what the per-pair rule gives it (4x the rupture distance)."""
    import math
    from granmix.capillary import BridgeLaw
    cfg = config.parse(raw, "default")
    s = scene.derive(cfg, "4d")
    v_sys = 1e-3 * 4 / 3 * math.pi * 1.0e-3 ** 3                  # R2 = 1.0 mm is the largest
    assert all(b.law.volume == pytest.approx(v_sys) for b in s.bridges)
    assert "volume_radius 0.001\n" in _render(cfg, "4d")
    raw["profiles"]["default"]["bridge_volume"] = "pair"
    cfg = config.parse(raw, "default")
    s_pair = scene.derive(cfg, "4d")
    fines = next(b for b in s_pair.bridges if (b.i, b.j) == (1, 1))
    assert fines.law.volume == pytest.approx(v_sys / 64)
    assert fines.law.rupture_distance == pytest.approx(
        BridgeLaw(0.25e-3, 0.25e-3, 1, fines.law.cos_theta, 1.0e-3).rupture_distance / 4)
    assert "volume_radius" not in _render(cfg, "4d")


def test_wetting_rule_min_or_mean_cosine(raw):
    """4d: small 20 deg, large 60 deg. min rule: the 1-2 bridge takes cos 60; mean: the mean."""
    import math
    c20, c60 = math.cos(math.radians(20)), math.cos(math.radians(60))
    law12 = lambda cfg: next(b.law for b in scene.derive(cfg, "4d").bridges if (b.i, b.j) == (1, 2))  # noqa: E731
    assert law12(config.parse(raw, "default")).cos_theta == pytest.approx(c60)
    raw["profiles"]["default"]["wetting_rule"] = "mean"
    cfg = config.parse(raw, "default")
    assert law12(cfg).cos_theta == pytest.approx(0.5 * (c20 + c60))
    assert re.search(rf"^pair_coeff +1 2 (\S+ ){{4}}{0.5 * (c20 + c60):.10g}$", _render(cfg, "4d"), re.M)  # granmix/contact
    raw["profiles"]["default"]["contact_style"] = "granular"
    assert f"pair_coeff      1 2 granmix/bridge {0.5 * (c20 + c60):.10g}" in _render(config.parse(raw, "default"), "4d")
    like = {(b.i, b.j): b.law.cos_theta for b in scene.derive(cfg, "4d").bridges}
    assert like[(1, 1)] == pytest.approx(c20) and like[(2, 2)] == pytest.approx(c60)


@pytest.mark.parametrize("key,value", [("bridge_volume", "largest"), ("bridge_viscosity", "yes"),
                                       ("wetting_rule", "max")])
def test_bridge_switches_refuse_bad_values(raw, key, value):
    raw["profiles"]["default"][key] = value
    with pytest.raises(config.ConfigError, match=f"profile default: {key} = "):
        config.parse(raw, "default")
