"""Loading, unit conversion, deduplication and one-line errors for bad configs."""
import dataclasses
import json
import re
import subprocess
import sys

import jsonschema
import pytest
import yaml

from granmix import config, engines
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


def test_a_case_naming_the_profiles_own_model_and_engine_shares_its_simulation(raw):
    """capillary: bridge and engine: lammps under a profile that uses both are the same physics:
    one simulation, not a second identical one; another model or engine is a simulation of its own."""
    raw["cases"]["4i_same"] = dict(raw["cases"]["4i"], capillary="bridge")
    raw["cases"]["4c_same"] = dict(raw["cases"]["4c"], engine="lammps")
    cfg = config.parse(raw, "default")
    assert cfg.sim_of["4i_same"] == "4i" and cfg.sim_of["4c_same"] == "4c" and cfg.sim_of["7b"] == "4i"
    raw["cases"]["4i_other"] = dict(raw["cases"]["4i"], capillary="table")
    raw["cases"]["4c_other"] = dict(raw["cases"]["4c"], engine="liggghts")
    cfg = config.parse(raw, "default")
    assert cfg.sim_of["4i_other"] == "4i_other" and cfg.sim_of["4c_other"] == "4c_other"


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
    (("cases", "4h", "theta2_deg"), 90, "case 4h: theta2_deg = 90: must be < 90.0 (a non-wetting surface"),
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
    (("profiles", "default", "youngs_modulus_rule"), "stiff", "profile default: youngs_modulus_rule = 'stiff'"),
    (("cases", "4h", "capillary"), "magic", "case 4h: capillary = 'magic': must be one of bridge, table"),
    (("cases", "4a", "capillary"), "table", "case 4a: capillary: only wet cases have a capillary model"),
    (("liquids", "water", "surface_tension_N_m"), 72, "liquid water: surface_tension_N_m = 72"),
    (("liquids", "water", "surface_tension_N_m"), 1e-300, "liquid water: surface_tension_N_m = 1e-300: must be >= 0.0001"),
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


# the checks a JSON Schema can express (type, range, choice, unknown key): the schema refuses these too
SCHEMA_CHECKS = re.compile(r"must be (a number|a whole number|>=? |<=? |one of|true or false)|unknown key")
CROSS_FIELD = {("profiles", "default", "slab_depth_in_large_d")}     # >= 2 x (1 + size_spread)
SCHEMA_BAD = [b for b in BAD if SCHEMA_CHECKS.search(b[2]) and b[0] not in CROSS_FIELD]


def _schema_errors(raw) -> list:
    return list(jsonschema.Draft202012Validator(config.SCHEMA).iter_errors(raw))


def test_the_schema_is_a_json_schema_and_names_what_the_code_has():
    """granmix/config.schema.yaml is valid Draft 2020-12, and its choices are the registries'."""
    jsonschema.Draft202012Validator.check_schema(config.SCHEMA)
    defs = config.SCHEMA["$defs"]
    assert config.ENGINES == engines.NAMES and defs["profile"]["properties"]["engine"]["default"] == engines.DEFAULT
    assert config._enum("analysis", "verdict_measure") == config.IS_MEASURES
    # the dataclasses' own defaults are the schema's
    for name, cls in (("profile", config.Profile), ("analysis", config.Analysis), ("guards", config.Guards)):
        for f in dataclasses.fields(cls):
            key = {"youngs_modulus": "youngs_modulus_Pa"}.get(f.name, f.name)
            p = defs[name]["properties"].get(key, {})
            if "default" in p and f.default is not dataclasses.MISSING:
                assert f.default == p["default"], (name, key)
    for name, cls in (("contact", config.Contact), ("analysis", config.Analysis), ("guards", config.Guards)):
        assert set(defs[name]["properties"]) == {f.name for f in dataclasses.fields(cls)}, name
    assert set(config.STUDIES) <= config.TOP_KEYS
    # every default the schema states is a value it accepts itself
    for name, d in defs.items():
        for key, p in d.get("properties", {}).items():
            if "default" in p:
                assert not list(jsonschema.Draft202012Validator(p).iter_errors(p["default"])), (name, key)


def test_the_shipped_config_passes_snakemakes_validate(raw):
    from snakemake.utils import validate
    validate(raw, str(config.SCHEMA_PATH), set_default=False)


@pytest.mark.parametrize("path,value,message", SCHEMA_BAD, ids=[".".join(b[0]) for b in SCHEMA_BAD])
def test_the_schema_refuses_what_parse_refuses_by_type_or_range(raw, path, value, message):
    assert not _schema_errors(raw)
    assert _schema_errors(_mutate(raw, path, value)), message


def test_a_schema_range_reaches_the_parser(raw, monkeypatch):
    """parse takes its bounds from the schema (one place): a tighter schema maximum is enforced."""
    monkeypatch.setitem(config._DEFS["profile"]["properties"], "revolutions",
                        dict(config._DEFS["profile"]["properties"]["revolutions"], maximum=4.0))
    with pytest.raises(config.ConfigError, match="profile default: revolutions = 5.0: must be <= 4.0"):
        config.parse(raw)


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


# --------------------------------------------------------------------------
# names: cases, liquids, profiles, fidelity and the references to them

INJECTED = ["bad\nshell touch FILE", "a b", "it's", '"q"', "$HOME", "{wildcards}", "x;rm", "a/b",
            "`id`", "", ".", "..", "tab\tname", "line\u2028sep"]


def _one_line(err) -> str:
    text = str(err.value)
    assert "\n" not in text and len(text.splitlines()) == 1, text
    return text


def _rename(d: dict, old, new) -> dict:
    return {(new if k == old else k): v for k, v in d.items()}


@pytest.mark.parametrize("name", INJECTED, ids=repr)
def test_a_bad_profile_name_is_refused_with_its_repr(raw, name):
    raw["profiles"][name] = raw["profiles"]["smoke"]
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert f"config.yaml: profiles: {name!r}: not a valid profile name" in _one_line(err)


@pytest.mark.parametrize("name", INJECTED, ids=repr)
def test_a_bad_case_name_is_refused_with_its_repr(raw, name):
    raw["cases"] = _rename(raw["cases"], "3a", name)
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert f"config.yaml: cases: {name!r}: not a valid case name" in _one_line(err)


@pytest.mark.parametrize("name", INJECTED, ids=repr)
def test_a_bad_liquid_name_is_refused_with_its_repr(raw, name):
    raw["liquids"] = _rename(raw["liquids"], "water", name)
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert f"config.yaml: liquids: {name!r}: not a valid liquid name" in _one_line(err)


@pytest.mark.parametrize("path,name,message", [
    (("fidelity",), "smoke\nshell touch FILE", "config.yaml: fidelity = 'smoke\\nshell touch FILE': not a valid profile name"),
    (("fidelity",), ["smoke"], "config.yaml: fidelity = ['smoke']: a profile name must be a string, got list"),
    (("fidelity",), None, "config.yaml: fidelity = None: a profile name must be a string"),
    (("cases", "4h", "dry_partner"), "4b; rm -rf", "case 4h: dry_partner = '4b; rm -rf': not a valid case name"),
    (("cases", "4h", "dry_partner"), ["4b"], "case 4h: dry_partner = ['4b']: a case name must be a string, got list"),
    (("cases", "4h", "dry_partner"), 4.5, "case 4h: dry_partner = 4.5: a case name must be a string, got float (quote it)"),
    (("cases", "4h", "liquid"), {"name": "water"}, "case 4h: liquid = {'name': 'water'}: a liquid name must be a string"),
    (("cases", "4h", "liquid"), "water\n", "case 4h: liquid = 'water\\n': not a valid liquid name"),
    (("cases", "4h", "liquid"), True, "case 4h: liquid = True: a liquid name must be a string, got bool"),
], ids=lambda v: repr(v)[:30])
def test_a_bad_reference_is_refused_naming_the_key(raw, path, name, message):
    with pytest.raises(config.ConfigError) as err:
        config.parse(_mutate(raw, path, name))
    assert message in _one_line(err)


@pytest.mark.parametrize("key,message", [
    (None, "config.yaml: cases: None: a case name must be a string, got NoneType"),
    (True, "config.yaml: cases: True: a case name must be a string, got bool"),
    (4.5, "config.yaml: cases: 4.5: a case name must be a string, got float (quote it)"),
    (("a", "b"), "config.yaml: cases: ('a', 'b'): a case name must be a string, got tuple"),
])
def test_a_case_key_that_is_not_a_name_is_refused(raw, key, message):
    raw["cases"][key] = raw["cases"]["3a"]
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert message in _one_line(err)


def test_numeric_names_are_their_decimal_strings(raw):
    """`3:` in YAML is the int 3: the case is named "3", and so is a reference to it."""
    raw["cases"] = _rename(raw["cases"], "3a", 3)
    raw["cases"]["3b"]["dry_partner"] = 3
    raw["cohesion"]["pairs"] = [[3 if c == "3a" else c for c in pr] for pr in raw["cohesion"]["pairs"]]
    raw["liquids"] = _rename(raw["liquids"], "water", 7)
    for c in raw["cases"].values():
        if "liquid" in c:
            c["liquid"] = 7
    raw["profiles"] = _rename(raw["profiles"], "smoke", 1)
    cfg = config.parse(raw, 1)
    assert "3" in cfg.cases and cfg.cases["3b"].dry_partner == "3"
    assert cfg.cases["3b"].liquid.name == "7" and cfg.fidelity == "1" and cfg.profile.name == "1"


def test_a_name_given_twice_once_as_a_number_is_refused(raw):
    raw["cases"][3] = raw["cases"]["3a"]
    raw["cases"]["3"] = raw["cases"]["3a"]
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert "config.yaml: cases: 3: given twice (as 3 and '3')" in _one_line(err)


def test_an_unknown_key_with_a_line_break_stays_one_line(raw):
    raw["cases"]["4h"]["R1_mm\nshell touch FILE"] = 1
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert "config.yaml: case 4h: 'R1_mm\\nshell touch FILE': unknown key" in _one_line(err)


@pytest.mark.parametrize("path,value,message", [
    (("cases", "4h", "R1_mm"), float("nan"), "case 4h: R1_mm = nan: must be finite"),
    (("cases", "4h", "R1_mm"), float("inf"), "case 4h: R1_mm = inf: must be finite"),
    (("cases", "4h", "R1_mm"), 10 ** 400, "case 4h: R1_mm = "),
    (("cases", "4h", "R1_mm"), 10 ** 5000, "case 4h: R1_mm = <a number of about 5001 digits>: must be <= 50.0"),
    (("guards", "checks_per_revolution"), float("inf"), "guards: checks_per_revolution = inf: must be finite"),
    (("guards", "checks_per_revolution"), float("nan"), "guards: checks_per_revolution = nan: must be finite"),
    (("experiment", "drum_diameter_mm"), 10 ** 400, "experiment: drum_diameter_mm = "),
    (("experiment", "rpm"), 1e300, "experiment: rpm = 1e+300: must be <= 600.0"),
    (("cases", "4h", "R2_mm"), "x" * 10000, "case 4h: R2_mm = 'xxxx"),
    (("accuracy", "pairs"), 5, "accuracy: pairs = 5: must be a list of [dry case, wet case]"),
    (("accuracy", "pairs"), [[["4c"], "4i"]], "accuracy: pairs[0] = [['4c'], '4i']: must be [dry case, wet case]"),
    (("accuracy", "base"), ["ladder"], "accuracy: base = ['ladder']: no such profile"),
    (("accuracy", "combos"), 3, "accuracy: combos = 3: must be a list of mappings"),
    (("accuracy", "ladder", "seed"), [[1]], "accuracy: ladder: seed = [1]: each value must be a number or a name"),
    (("accuracy", "ladder", "capillary"), ["a b"], "accuracy: ladder: capillary = 'a b': each value must be"),
    (("profiles", "default", "cohesion_rule"), ["drum"], "profile default: cohesion_rule = ['drum']: must be one of"),
], ids=lambda v: ".".join(v) if isinstance(v, tuple) else config._show(v)[:20])
def test_values_no_python_can_hold_give_one_short_line(raw, path, value, message):
    with pytest.raises(config.ConfigError) as err:
        config.parse(_mutate(raw, path, value))
    text = _one_line(err)
    assert message in text and len(text) < 400


def test_unknown_keys_of_mixed_types_are_reported_not_sorted_into_a_crash(raw):
    raw["cases"]["4h"][3] = 1
    raw["cases"]["4h"]["zz"] = 1
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert "config.yaml: case 4h: zz: unknown key" in _one_line(err)


def test_a_profile_without_froude_or_rpm_needs_a_sane_experiment(raw):
    raw["experiment"]["rpm"] = 600
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert "config.yaml: profile cluster: froude is missing, and the experiment's" in _one_line(err)


# --------------------------------------------------------------------------
# YAML: duplicate keys, syntax errors, the file named


def test_a_case_given_twice_in_yaml_is_refused_naming_file_and_line(tmp_path):
    text = (ROOT / "config.yaml").read_text()
    line = next(ln for ln in text.splitlines() if ln.startswith("  4h:"))
    f = tmp_path / "mine.yaml"
    f.write_text(text.replace(line, line + "\n" + line))
    lineno = text.splitlines().index(line) + 2
    with pytest.raises(config.ConfigError) as err:
        config.load(f)
    assert _one_line(err) == f"{f}: line {lineno}: duplicate key '4h'"


def test_a_key_given_twice_inside_a_mapping_is_refused(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("contact:\n  poisson: 0.25\n  friction: 0.4\n  poisson: 0.3\n")
    with pytest.raises(config.ConfigError) as err:
        config.load_raw(f)
    assert _one_line(err) == f"{f}: line 4: duplicate key 'poisson'"
    f.write_text("a: {x: 1, y: 2, x: 3}\n")
    with pytest.raises(config.ConfigError, match=r"c.yaml: line 1: duplicate key 'x'$"):
        config.load_raw(f)


def test_merge_keys_still_override_and_yaml_12_floats_still_read(tmp_path):
    f = tmp_path / "c.yaml"
    f.write_text("base: &b {x: 1, y: 2.0e5}\nuse:\n  <<: *b\n  x: 3\n")
    assert config.load_raw(f) == {"base": {"x": 1, "y": 2.0e5}, "use": {"x": 3, "y": 2.0e5}}


@pytest.mark.parametrize("text,message", [
    ("cases: [1, 2\n", "line 2: not valid YAML: expected ',' or ']'"),
    ("a: b: c\n", "line 1: not valid YAML: mapping values are not allowed here"),
    ("a: 2001-13-45\n", "not valid YAML: ValueError: month must be in 1..12"),
    ("a: " + "9" * 5000 + "\n", "not valid YAML: ValueError"),
    ("a: !!python/object:os.system {}\n", "not valid YAML: could not determine a constructor"),
    ("[" * 5000 + "\n", "not valid YAML: nested too deeply"),
    ("a:\n\tb: 1\n", "line 2: not valid YAML: found character '\\t' that cannot start any token"),
])
def test_bad_yaml_is_one_line_naming_the_file(tmp_path, text, message):
    f = tmp_path / "c.yaml"
    f.write_text(text)
    with pytest.raises(config.ConfigError) as err:
        config.load_raw(f)
    assert _one_line(err).startswith(f"{f}: ") and message in str(err.value)


def test_unreadable_files_are_one_line(tmp_path):
    with pytest.raises(config.ConfigError, match=r"nothing.yaml: cannot read: No such file"):
        config.load_raw(tmp_path / "nothing.yaml")
    (tmp_path / "bin.yaml").write_bytes(b"\xff\xfe\x00a")
    with pytest.raises(config.ConfigError, match=r"bin.yaml: cannot read: not UTF-8 text"):
        config.load_raw(tmp_path / "bin.yaml")


# --------------------------------------------------------------------------
# particle budget and size ratio


def test_a_huge_scene_is_refused_quickly_naming_the_case(raw):
    import time
    raw["cases"]["4h"].update(R1_mm=0.02, R2_mm=5)
    t0 = time.perf_counter()
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert time.perf_counter() - t0 < 1.0
    assert "config.yaml: case 4h: R2_mm = 5: R2_mm / R1_mm = 250: must be <= 20" in _one_line(err)


def test_more_particles_than_max_particles_are_refused(raw):
    raw["profiles"]["default"].pop("affordable_particles", None)   # a scene that would be built
    raw["profiles"]["default"]["min_particles"] = 3_000_000
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw, "default")
    assert _one_line(err).startswith("config.yaml: case 3a: profile default: about 3000000 particles > "
                                     "max_particles 2000000 (radii ratio 1): shrink the drum or raise "
                                     "max_particles knowingly")
    raw["profiles"]["default"]["max_particles"] = 5_000_000
    cfg = config.parse(raw, "default")
    assert cfg.profile.max_particles == 5_000_000
    # a profile that is not selected is not budgeted (the ladder builds its own from the base)
    raw["profiles"]["default"]["max_particles"] = 10
    assert config.parse(raw, "smoke").profiles["default"].max_particles == 10


def test_a_wide_drum_is_refused_too(raw):
    raw["profiles"]["default"].update(drum_diameter_in_large_d=1000, min_particles=0, affordable_particles=0)
    with pytest.raises(config.ConfigError, match=r"^config.yaml: case 4a: profile default: about \d+ particles > "
                                                 r"max_particles 2000000 \(radii ratio 4\)"):
        config.parse(raw, "default")


@pytest.mark.parametrize("value,message", [
    (0, "max_particles = 0: must be >= 1"), (1.5, "max_particles = 1.5: must be a whole number"),
    (10 ** 9, "max_particles = 1000000000: must be <= 100000000"), ("many", "max_particles = 'many': must be a number"),
])
def test_max_particles_range(raw, value, message):
    raw["profiles"]["smoke"]["max_particles"] = value
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw)
    assert f"config.yaml: profile smoke: {message}" in _one_line(err)


def test_the_estimate_is_the_scenes_count(raw):
    from granmix import scene
    cfg = config.parse(raw, "default")
    assert cfg.profile.max_particles == config.MAX_PARTICLES
    for sim in cfg.sims():
        s = scene.derive(cfg, sim)
        c = cfg.cases[sim]
        assert config.scene_size(c, cfg.profile) == pytest.approx((s.drum_radius, s.slab_depth))
        assert config.estimated_particles(c, cfg.profile) == pytest.approx(
            config.expected_count(s.drum_radius, c, s.slab_depth, s.packing_fraction, s.size_spread))
        assert config.max_bridges_per_particle(s.radius, s.size_spread) == \
            config.max_bridges_per_particle(s.radius, s.size_spread)


def _pair(raw, r1, r2):
    raw["cases"]["xd"] = {"R1_mm": r1, "R2_mm": r2, "rho1_g_cm3": 2.5, "rho2_g_cm3": 2.5}
    raw["cases"]["xw"] = dict(raw["cases"]["xd"], theta1_deg=20, theta2_deg=60, liquid="water", dry_partner="xd")
    return raw


def _small_drum(raw):
    """The stop-9 default scene (a 12 large-diameter drum grown to 3100 particles), with no
    affordability cap: these tests are about the refusals, not about the shipped profile."""
    raw["profiles"]["default"].update(drum_diameter_in_large_d=12, min_particles=3100)
    raw["profiles"]["default"].pop("affordable_particles", None)
    return raw


def test_size_ratio_twenty_dry_is_allowed_but_its_bridge_partner_lists_are_budgeted(raw):
    raw = _pair(_small_drum(raw), 0.05, 1.0)
    del raw["cases"]["xw"]
    cfg = config.parse(raw, "default")                     # dry: about half a million particles
    assert 4e5 < config.estimated_particles(cfg.cases["xd"], cfg.profile) < config.MAX_PARTICLES
    raw = _pair(raw, 0.05, 1.0)
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw, "default")
    assert _one_line(err).startswith("config.yaml: case xw: profile default: bridge partner lists of about ")
    raw["cases"]["xw"]["capillary"] = "table"                 # no partner lists
    config.parse(raw, "default")
    raw = _pair(raw, 0.049, 1.0)
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw, "default")
    assert "config.yaml: case xd: R2_mm = 1: R2_mm / R1_mm = 20.4: must be <= 20" in _one_line(err)


def test_a_case_the_profile_cannot_afford_is_unresolved_and_never_refused_or_built(raw):
    raw = _pair(raw, 0.05, 1.0)                                # ratio 20 at the 30 d floor: millions
    raw["profiles"]["default"].update(affordable_particles=6000, run_unresolved=False)
    cfg = config.parse(raw, "default")                         # no max_particles refusal: never built
    n = config.estimated_particles(cfg.cases["xd"], cfg.profile)
    assert n > config.MAX_PARTICLES
    from granmix.scene import derive
    s = derive(cfg, "xd")
    assert s.unresolved == f"about {n:.0f} particles > affordable_particles 6000 of this profile"
    assert derive(cfg, "3a").unresolved == ""                  # 820 particles: affordable, resolved
    raw["profiles"]["default"]["run_unresolved"] = True        # simulates scenes below the floor, not above
    cfg = config.parse(raw, "default")                         # the budget: still never built, no refusal
    assert config.unaffordable(cfg.cases["xd"], cfg.profile)
    raw["profiles"]["default"]["affordable_particles"] = 0     # affordable after all: the budget applies
    with pytest.raises(config.ConfigError) as err:
        config.parse(raw, "default")
    assert "particles > max_particles" in _one_line(err)


# --------------------------------------------------------------------------
# load_workflow: Snakemake's route (config.yaml, --configfile, --config)


def _yaml(path, data):
    path.write_text(yaml.safe_dump(data))
    return path


def test_workflow_defaults_to_the_shipped_file(raw):
    merged, files = config.load_workflow([], {}, default=ROOT / "config.yaml")
    assert merged == raw and files == [str(ROOT / "config.yaml")]


def test_workflow_merges_files_in_order_then_overrides(raw, tmp_path):
    a = _yaml(tmp_path / "a.yaml", {"fidelity": "smoke", "profiles": {"smoke": {"revolutions": 2.0}}})
    b = _yaml(tmp_path / "b.yaml", {"profiles": {"smoke": {"seed": 7}}, "liquids": {"oil": {
        "surface_tension_N_m": 0.03, "viscosity_Pa_s": 0.1}}})
    merged, files = config.load_workflow([a, b], {"profiles": {"smoke": {"seed": "9"}}}, default=ROOT / "config.yaml")
    assert files == [str(ROOT / "config.yaml"), str(a), str(b)]
    cfg = config.parse(merged)
    assert cfg.fidelity == "smoke" and cfg.profile.revolutions == 2.0 and cfg.profile.seed == 9
    assert cfg.profile.settle_s == raw["profiles"]["smoke"]["settle_s"]        # merged, not replaced
    assert set(cfg.profiles["smoke"].__dataclass_fields__) and "water" in merged["liquids"] and "oil" in merged["liquids"]


def test_workflow_replace_default_and_a_missing_default(raw, tmp_path):
    full = _yaml(tmp_path / "full.yaml", dict(raw, fidelity="smoke"))
    merged, files = config.load_workflow([full], {}, replace_default=True, default=ROOT / "config.yaml")
    assert files == [str(full)] and merged["fidelity"] == "smoke"
    merged, files = config.load_workflow([full], {}, default=tmp_path / "absent.yaml")
    assert files == [str(full)]
    with pytest.raises(config.ConfigError, match=r"absent.yaml: cannot read: No such file"):
        config.load_workflow([], {}, default=tmp_path / "absent.yaml")
    merged, files = config.load_workflow([], {"fidelity": "smoke"}, replace_default=True)
    assert merged == {"fidelity": "smoke"} and files == []


def test_workflow_files_are_read_strictly(tmp_path):
    f = tmp_path / "dup.yaml"
    f.write_text("fidelity: smoke\nfidelity: default\n")
    with pytest.raises(config.ConfigError) as err:
        config.load_workflow([f], {}, default=ROOT / "config.yaml")
    assert _one_line(err) == f"{f}: line 2: duplicate key 'fidelity'"
    f.write_text("- a\n- b\n")
    with pytest.raises(config.ConfigError, match=r"dup.yaml: top level: must be a mapping of config keys, got list"):
        config.load_workflow([f], {}, default=ROOT / "config.yaml")
    f.write_text("a: &x {b: *x}\n")
    with pytest.raises(config.ConfigError, match=r"dup.yaml: b: a mapping that contains itself"):
        config.load_workflow([f], {}, replace_default=True)


def test_workflow_overrides_read_numbers_as_yaml_12(raw):
    merged, _ = config.load_workflow([], {"fidelity": "smoke", "profiles": {"smoke": {
        "youngs_modulus_Pa": "1.0e6", "min_particles": "500", "froude": ".5e-1", "capillary": "table"}}},
        default=ROOT / "config.yaml")
    p = config.parse(merged).profile
    assert (p.youngs_modulus, p.min_particles, p.froude, p.capillary) == (1e6, 500, 0.05, "table")
    merged, _ = config.load_workflow([], {"profiles": {"smoke": {"revolutions": ".nan"}}}, default=ROOT / "config.yaml")
    with pytest.raises(config.ConfigError, match="profile smoke: revolutions = nan: must be finite"):
        config.parse(merged)


def test_an_unknown_override_is_refused_naming_it_and_config(raw):
    merged, _ = config.load_workflow([], {"fidelty": "smoke"}, default=ROOT / "config.yaml")
    with pytest.raises(config.ConfigError) as err:
        config.parse(merged)
    assert _one_line(err).startswith("config.yaml: top level: fidelty: unknown key (a key of a config file "
                                     "or of --config fidelty=...; allowed: accuracy, analysis")


def test_the_config_file_override_replaces_the_default(raw, tmp_path):
    other = _yaml(tmp_path / "other.yaml", dict(raw, fidelity="smoke"))
    merged, files = config.load_workflow([], {"config_file": str(other)}, default=ROOT / "config.yaml")
    assert files == [str(other)] and "config_file" not in merged and merged["fidelity"] == "smoke"
    with pytest.raises(config.ConfigError, match=r"^--config config_file = 3: must be a file name$"):
        config.load_workflow([], {"config_file": 3})


def test_snakemake_refuses_an_unknown_config_key_in_one_line():
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-n", "all", "--config", "fidelty=smoke"],
                          cwd=ROOT, capture_output=True, text=True)
    out = proc.stderr + proc.stdout
    assert proc.returncode != 0 and "Traceback" not in out
    assert any(ln.startswith("config.yaml + --config: top level: fidelty: unknown key") and "--config fidelty=" in ln
               for ln in out.splitlines())


# --------------------------------------------------------------------------
# python -m granmix classify

from granmix import cli                                                     # noqa: E402

PAIR = {"R1": "0.25", "R2": "1", "rho1": "2.5", "rho2": "2.5", "theta1": "20", "theta2": "60"}


def _cli(argv, capsys):
    rc = cli.main(argv)
    out = capsys.readouterr()
    return rc, out.out, out.err


def _pair_args(**change):
    return ["classify"] + [f"--{k}={v}" for k, v in (PAIR | change).items()]


def test_classify_a_pair_as_before(capsys):
    rc, out, err = _cli(_pair_args(), capsys)
    assert rc == 0 and err == ""
    import json
    assert json.loads(out)["phase"] == "E"


@pytest.mark.parametrize("opt", list(PAIR) + ["gamma"])
@pytest.mark.parametrize("value", ["nan", "inf", "-inf", "0", "-1", "1e-300", "1e300"])
def test_classify_refuses_bad_numbers_in_one_line(capsys, opt, value):
    rc, out, err = _cli(_pair_args(**{opt: value}), capsys)
    if opt.startswith("theta") and value in ("0", "1e-300"):
        assert rc == 0 and err == ""     # the config's wetting angles: [0, 90) degrees, 0 is perfect wetting
        return
    assert rc == 2 and out == ""
    assert err.endswith("\n") and err.count("\n") == 1 and err.startswith(f"classify: --{opt} = ")


def test_classify_a_case_with_pair_options_is_refused(capsys):
    rc, out, err = _cli(["classify", "4d", "--R1", "5"], capsys)
    assert rc == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("classify: give either a CASE or the pair options") and "--R1" in err
    rc, _, err = _cli(["classify", "4d", "--gamma", "0.05"], capsys)
    assert rc == 2 and "not both" in err


def test_classify_usage_errors_are_one_line(capsys):
    with pytest.raises(SystemExit) as ex:
        cli.main(["classify", "--R1", "abc"])
    err = capsys.readouterr().err
    assert ex.value.code == 2 and err.count("\n") == 1 and "--R1: invalid float value: 'abc'" in err


def test_classify_any_float_gives_json_or_one_line(capsys):
    """Property: for every float on every option, exit 0 with JSON, or 2 with one line; never a traceback."""
    import contextlib
    import io
    import json
    from hypothesis import given, settings, strategies as st

    @settings(max_examples=300, deadline=None, derandomize=True, database=None)
    @given(st.sampled_from(list(PAIR) + ["gamma"]), st.floats(allow_nan=True, allow_infinity=True),
           st.dictionaries(st.sampled_from(list(PAIR)), st.floats(0.05, 40.0)))
    def check(opt, value, others):
        argv = _pair_args(**({k: repr(v) for k, v in others.items()} | {opt: repr(value)}))
        out, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            rc = cli.main(argv)
        if rc == 0:
            assert json.loads(out.getvalue())["phase"] in ("E", "M", "boundary") and err.getvalue() == ""
        else:
            assert rc == 2 and out.getvalue() == "" and err.getvalue().count("\n") == 1
            assert err.getvalue().startswith("classify: --")

    check()


def test_an_error_of_a_merged_config_names_every_file_merged(capsys, tmp_path):
    """A case added in an override file: its bad key is looked for there, not in config.yaml alone."""
    over = tmp_path / "pair.yaml"
    over.write_text("cases:\n  g1: {R1_mm: -0.5, R2_mm: 1.5, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}\n")
    rc, out, err = _cli(["estimate", "--config", str(ROOT / "config.yaml"), "--configfile", str(over)], capsys)
    assert rc == 2 and err.strip().splitlines() == [
        f"{ROOT / 'config.yaml'} + {over}: case g1: R1_mm = -0.5: must be >= 0.01 (in mm, not m)"]
    rc, out, err = _cli(["estimate", "--config", str(over)], capsys)             # a base file of its own
    assert rc == 2 and err.startswith(f"{over}: experiment: drum_diameter_mm is missing")   # not config.yaml


def test_a_profile_too_short_in_frames_for_any_verdict_is_refused(raw):
    from granmix import scene
    raw["profiles"]["default"].update(dumps_per_revolution=1, revolutions_cap=0.0)
    with pytest.raises(config.ConfigError, match=r"^config.yaml: profile default: dumps_per_revolution = 1: case 3a's "
                       r"runs have 6 frames, fewer than analysis.min_window_frames 8: "):
        scene.derive(config.parse(raw, "default"), "3a")
    raw["profiles"]["default"].update(dumps_per_revolution=3, revolutions=2.2)   # ceil(6.6) + 1 = 8 frames: enough
    assert scene.derive(config.parse(raw, "default"), "3a").rotate_steps > 0
    raw["profiles"]["smoke"].update(dumps_per_revolution=4)           # plumbing: no verdict is asked of it
    scene.derive(config.parse(raw, "smoke"), "3a")


@pytest.mark.parametrize("name", ["sims", "Sims", "logs", "accuracy", "summary.csv", "report.HTML"])
def test_a_case_named_like_an_entry_of_the_results_tree_is_refused(raw, name):
    raw["cases"][name] = raw["cases"]["4c"]
    with pytest.raises(config.ConfigError, match=rf"^config.yaml: cases: {re.escape(name)}: a case name may not be"):
        config.parse(raw, "default")


def test_classify_reads_a_case_of_an_override_file(capsys, tmp_path):
    over = tmp_path / "pair.yaml"
    over.write_text("cases:\n  g1: {R1_mm: 0.5, R2_mm: 1.5, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5}\n"
                    "  g2: {R1_mm: 0.5, R2_mm: 1.5, rho1_g_cm3: 2.5, rho2_g_cm3: 2.5, theta1_deg: 30, "
                    "theta2_deg: 60, liquid: water, dry_partner: g1}\n")
    rc, out, err = _cli(["classify", "--config", str(ROOT / "config.yaml"), "--configfile", str(over), "g2"], capsys)
    assert rc == 0 and json.loads(out)["case"] == "g2", err


def test_estimate_writes_its_rows_as_csv(capsys, tmp_path):
    import csv as csv_mod
    out = tmp_path / "estimate.csv"
    rc, _, _ = _cli(["estimate", "--config", str(ROOT / "config.yaml"), "--csv", str(out)], capsys)
    rows = {r["sim"]: r for r in csv_mod.DictReader(out.open())}
    assert rc == 0 and rows["4d"]["estimated_core_min"] == "" and float(rows["4i"]["estimated_core_min"]) > 0
    assert "UNRESOLVED" in rows["4d"]["resolution"]
