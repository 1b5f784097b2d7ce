"""Loading, unit conversion, deduplication and one-line errors for bad configs."""
import subprocess
import sys

import pytest
import yaml

from granmix import config
from conftest import ROOT


def test_shipped_config_converts_to_si(raw):
    cfg = config.parse(raw, "default")
    c = cfg.cases["5b"]
    assert c.particles[0].radius == pytest.approx(0.9e-3)
    assert c.particles[0].density == pytest.approx(1400.0)
    assert c.particles[1].contact_angle == pytest.approx(70 * 3.141592653589793 / 180)
    assert c.liquid.surface_tension == 0.072 and c.liquid.viscosity == 1e-3
    assert cfg.profile.youngs_modulus == 1e6     # "1.0e6" is a float, not a string
    # 7.5 rpm in a 140 mm drum: Fr = omega^2 R / g
    assert cfg.experiment.froude == pytest.approx((7.5 * 2 * 3.141592653589793 / 60) ** 2 * 0.07 / 9.81)


def test_identical_cases_share_one_simulation(raw):
    cfg = config.parse(raw)
    assert cfg.sim_of["7a"] == "4c" and cfg.sim_of["7b"] == "4i" and cfg.sim_of["7c"] == "5a"
    assert cfg.sim_of["7d"] == "7d" and cfg.sim_of["4h"] == "4h"
    assert len(cfg.sims()) == 17 and len(cfg.cases) == 20


def test_a_case_can_pick_its_own_capillary_model(raw):
    """Same particles, other model: a simulation of its own, the profile's model elsewhere."""
    raw["cases"]["4i_table"] = dict(raw["cases"]["4i"], capillary="table")
    cfg = config.parse(raw, "default")
    assert cfg.profile.capillary == "bridge"
    assert cfg.sim_of["4i_table"] == "4i_table" and cfg.sim_of["7b"] == "4i"
    assert cfg.cases["4i_table"].capillary_model(cfg.profile) == "table"
    assert cfg.cases["4i"].capillary_model(cfg.profile) == "bridge"
    assert cfg.cases["4c"].capillary_model(cfg.profile) is None


def test_all_cases_of_table_one_present(raw):
    cfg = config.parse(raw)
    expected = "3a 3b 4a 4b 4c 4d 4e 4f 4g 4h 4i 4j 4k 4l 5a 5b 7a 7b 7c 7d".split()
    assert sorted(cfg.cases) == expected
    for n, c in cfg.cases.items():
        assert c.wet == (c.dry_partner is not None), n


def _mutate(raw, path, value):
    d = raw
    for k in path[:-1]:
        d = d[k]
    if value is KeyError:
        del d[path[-1]]
    else:
        d[path[-1]] = value
    return raw


BAD = [
    (("cases", "4h", "R1_mm"), -0.4, "case 4h: R1_mm = -0.4: must be >= 0.01"),
    (("cases", "4h", "R2_mm"), "big", "case 4h: R2_mm = 'big': must be a number"),
    (("cases", "4h", "theta1_deg"), 95, "case 4h: theta1_deg = 95"),
    (("cases", "4h", "theta2_deg"), 90, "case 4h: theta2_deg = 90.0: must be < 90"),
    (("cases", "4h", "dry_partner"), "9z", "case 4h: dry_partner = '9z': no such case"),
    (("cases", "4h", "dry_partner"), "4e", "case 4h: dry_partner = '4e': that case is wet"),
    (("cases", "4h", "dry_partner"), "4c", "case 4h: dry_partner = '4c': its particles"),
    (("cases", "4h", "dry_partner"), KeyError, "case 4h: dry_partner is missing"),
    (("cases", "4h", "liquid"), "oil", "case 4h: liquid = 'oil': not defined"),
    (("cases", "4h", "radius_mm"), 1.0, "case 4h: radius_mm: unknown key"),
    (("cases", "4a", "theta1_deg"), 20, "case 4a: theta2_deg is missing"),
    (("profiles", "default", "timestep_fraction"), 0, "profile default: timestep_fraction = 0"),
    (("profiles", "default", "revolutions"), True, "profile default: revolutions = True: must be a number"),
    (("profiles", "default", "slab_depth_in_large_d"), 1.5, "profile default: slab_depth_in_large_d = 1.5: must be >= 2.1"),
    (("profiles", "default", "capillary"), "magic", "profile default: capillary = 'magic'"),
    (("cases", "4h", "capillary"), "magic", "case 4h: capillary = 'magic': must be one of bridge, table"),
    (("cases", "4a", "capillary"), "table", "case 4a: capillary: only wet cases have a capillary model"),
    (("liquids", "water", "surface_tension_N_m"), 72, "liquid water: surface_tension_N_m = 72"),
    (("guards", "max_overlap_fraction"), 0.9, "guards: max_overlap_fraction = 0.9: must be <= 0.5"),
    (("guards", "checks_per_revolution"), 2.5, "guards: checks_per_revolution = 2.5: must be a whole number"),
    (("profiles", "default", "steps_per_collision"), 0, "profile default: steps_per_collision = 0: must be >= 1.0"),
    (("profiles", "default", "mpi_ranks"), 0, "profile default: mpi_ranks = 0: must be >= 1"),
    (("profiles", "default", "mpi_ranks"), 1.5, "profile default: mpi_ranks = 1.5: must be a whole number"),
    (("profiles", "default", "contact_style"), "hooke", "profile default: contact_style = 'hooke': must be one of"),
    (("contact", "restitution"), 1.5, "contact: restitution = 1.5: must be <= 1.0"),
    (("analysis", "verdict_measure"), "IS_foo", "analysis: verdict_measure = 'IS_foo'"),
    (("fidelity",), "ultra", "fidelity = 'ultra': no such profile"),
]


@pytest.mark.parametrize("path,value,message", BAD, ids=[".".join(b[0]) for b in BAD])
def test_bad_value_gives_one_line_naming_case_and_key(raw, path, value, message):
    with pytest.raises(config.ConfigError) as err:
        config.parse(_mutate(raw, path, value))
    text = str(err.value)
    assert message in text
    assert "\n" not in text


def test_snakemake_refuses_bad_config_before_running(raw, tmp_path):
    """The workflow stops at parse time with the validator's line, no job planned."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(_mutate(raw, ("cases", "4h", "R1_mm"), -0.4)))
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "all", "--config",
                           f"config_file={bad}"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0
    assert "case 4h: R1_mm = -0.4: must be >= 0.01" in proc.stderr + proc.stdout
    assert "Job stats" not in proc.stdout


def test_snakemake_refuses_a_start_that_cannot_be_packed(raw, tmp_path):
    raw["profiles"]["default"]["packing_fraction"] = 0.64
    raw["profiles"]["default"]["drum_diameter_in_large_d"] = 6
    raw["profiles"]["default"]["min_particles"] = 0
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(raw))
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "all", "--config",
                           f"config_file={bad}"], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode != 0
    line = [ln for ln in (proc.stderr + proc.stdout).splitlines() if "packing_fraction = 0.64" in ln]
    assert line and line[0].startswith("config.yaml: case 3a: profile default:")
