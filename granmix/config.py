"""Load and validate config.yaml, and convert it to SI.

This is the only place where paper units (mm, g/cm^3, degrees) become SI:
everything downstream of `load()` is SI. A bad value raises ConfigError with
one line that names the case (or section) and the key, before any simulation.

Routes in: `parse(dict)` (anything already in Python), `load(path)` / `load_raw(path)`
(one YAML file, strict: duplicate keys refused) and `load_workflow(configfiles,
overrides)` (Snakemake's merge of config.yaml, --configfile files and --config values).
Every route ends in `parse`, and `parse` raises nothing but ConfigError.
"""
from __future__ import annotations

import copy
import math
import re
import reprlib
from dataclasses import dataclass, field, asdict, replace
from pathlib import Path
from typing import Any

import yaml


MM = 1e-3
G_CM3 = 1e3
DEG = math.pi / 180.0


# characters str.splitlines() breaks on: none may reach a message raw
_LINE_BREAKS = "\n\r\v\f\x1c\x1d\x1e\x85\u2028\u2029"
_ESCAPE_BREAKS = str.maketrans({c: repr(c)[1:-1] for c in _LINE_BREAKS})


class ConfigError(ValueError):
    """One-line, user-facing description of a bad config value.

    Any line break that slips into the text (a YAML error quoting the file, say) is
    written as its escape, so the message is always exactly one line.
    """

    def __init__(self, message: str = ""):
        super().__init__(str(message).translate(_ESCAPE_BREAKS))


# structure, types, ranges, defaults and choices of config.yaml: one JSON Schema, read here and
# by the Snakefile's validate() (granmix/config.schema.yaml)
SCHEMA_PATH = Path(__file__).with_name("config.schema.yaml")
SCHEMA: dict = yaml.safe_load(SCHEMA_PATH.read_text(encoding="utf-8"))
_DEFS: dict = SCHEMA["$defs"]


def _pattern(definition: str) -> re.Pattern:
    return re.compile(_DEFS[definition]["pattern"].removeprefix("^").removesuffix("$"))


def _enum(definition: str, key: str) -> tuple[str, ...]:
    return tuple(_DEFS[definition]["properties"][key]["enum"])


# names of cases, liquids and profiles (the schema's patterns): they become paths, Snakemake
# wildcards and deck comments, so nothing a shell, Snakemake or LAMMPS would read as syntax.
# Profile names may also hold '+', which the accuracy ladder writes into its point profiles
# ("accuracy-youngs_modulus_Pa-2e+06", "accuracy-a-1+b-2"). Names made of dots only
# ("." and "..") are refused: as a folder they would leave results/.
NAME_RE = _pattern("name")
PROFILE_NAME_RE = _pattern("profile_name")
NAME_CHARS = "letters, digits, '_', '.' and '-' only"
PROFILE_NAME_CHARS = "letters, digits, '_', '.', '-' and '+' only"

MAX_PARTICLES = _DEFS["profile"]["properties"]["max_particles"]["default"]
REPLICATE_MARK = "+r"           # run id of replicate k >= 2 of a simulation: f"{sim}+r{k}"


def split_run(run: str) -> tuple[str, int]:
    """'4c+r3' -> ('4c', 3); '4c' -> ('4c', 1)."""
    sim, mark, k = run.partition(REPLICATE_MARK)
    return (sim, int(k)) if mark else (run, 1)
MAX_RADII_RATIO = 20.0          # R_large / R_small of a case
PARTNER_SLOTS_PER_PARTICLE = 200  # bridge partner budget: max_particles x this many slots


@dataclass(frozen=True)
class Particle:
    radius: float            # m
    density: float           # kg/m^3
    contact_angle: float | None  # rad, None when dry


@dataclass(frozen=True)
class Liquid:
    name: str
    surface_tension: float   # N/m
    viscosity: float         # Pa s


@dataclass(frozen=True)
class Case:
    name: str
    particles: tuple[Particle, Particle]
    liquid: Liquid | None
    dry_partner: str | None
    capillary: str | None = None     # overrides the profile's model for this wet case
    engine: str | None = None        # overrides the profile's engine for this case

    @property
    def wet(self) -> bool:
        return self.liquid is not None

    def physics_key(self, profile: "Profile") -> tuple:
        """What makes two cases the same simulation under a profile (names do not): a case
        that names the profile's own capillary model or engine is the same simulation."""
        return (self.particles, self.liquid, self.capillary_model(profile), self.engine or profile.engine)

    def capillary_model(self, profile: "Profile") -> str | None:
        if not self.wet:
            return None
        return self.capillary or profile.capillary


@dataclass(frozen=True)
class Contact:
    poisson: float
    restitution: float
    friction: float
    wall_friction: float


@dataclass(frozen=True)
class Profile:
    name: str
    drum_diameter_in_large_d: float
    min_particles: int
    slab_depth_in_large_d: float
    youngs_modulus: float     # Pa
    timestep_fraction: float
    steps_per_collision: float
    revolutions: float
    froude: float | None
    rpm: float | None
    dumps_per_revolution: int
    settle_s: float
    packing_fraction: float
    size_spread: float
    cohesion_scale: float
    cohesion_rule: str        # "none", "drum": also x D_sim / D_experiment (keeps Bo_g d / D), or
                              # "bond": lowered so that no pair's Bo_g exceeds bond_number_cap
    contact_style: str        # "granmix" (the plugin's fused contact + bridge kernel, the default),
                              # "granular" (pair granular, its reference) or "hertz_history" (dry only)
    capillary: str
    seed: int
    mpi_ranks: int = 1        # >1: the simulate rule asks for this many cores; the deck tiles them by RCB
    plumbing_only: bool = False  # the report says in a banner that it shows no physics (smoke)
    engine: str = "lammps"        # granmix.engines: which DEM code runs the decks (a case may override it)
    max_particles: int = MAX_PARTICLES  # refuse a scene estimated to hold more (check_particle_budget)
    bond_number_cap: float | None = None  # cohesion_rule "bond": the cap on the case's largest Bo_g
    # the paper's bridge model, and its deviations as switches (README: Wet)
    bridge_volume: str = "system"     # "system": 0.1 % of the largest particle, every bridge; "pair": of its pair's larger
    bridge_viscosity: bool = False    # the paper avoided liquid-bridge viscosity: the Nase force only when asked
    wetting_rule: str = "min"         # unlike pairs: "min" cosine (the classifier's) or "mean" of both cosines
    youngs_modulus_rule: str = "fixed"  # "bed_load": a case whose bed load would overlap its smallest particles
                                        # past the guard is stiffened just enough (granmix/stiffness.py)
    replicates: int = 1               # packing seeds seed, seed+1, ...: dry and wet paired by seed
    run_unresolved: bool = False      # simulate scenes below the resolution floor anyway (plumbing
                                      # profiles); their verdicts still say `unresolved`
    affordable_particles: int = 0     # >0: a case whose scene holds more is `unresolved` (not affordable in
                                      # this profile), never shrunk below the floor to fit
    # a run's length (README: Run length): `revolutions`, then lengthened by revolutions_step
    # until the verdict measure passes the plateau test or the run is revolutions_cap long
    revolutions_cap: float = 0.0      # 0: every run is exactly `revolutions` long
    revolutions_step: float = 0.0


@dataclass(frozen=True)
class Analysis:
    radial_bins: int
    sector_bins: int
    min_cell_particles: int
    verdict_measure: str
    verdict_sigma: float
    # the paper's IS: square cells this many large diameters across, floor from shuffled labels
    cell_size_in_large_d: float = 3.0
    floor_shuffles: int = 8
    # the averaging window: from the detected plateau on (stats.asymptotic_stationary)
    min_window_frames: int = 8
    min_window_fraction: float = 0.25
    # a scene smaller than this measures its own walls, not mixing: such a case is `unresolved`
    resolution_min_drum_in_large_d: float = 30.0
    resolution_min_large_particles: int = 300


@dataclass(frozen=True)
class Guards:
    """Numerical-health limits every run is held to (README: Guards)."""
    max_overlap_fraction: float      # of the smaller radius of a pair
    energy_factor: float             # KE limit in units of M g D (bed mass, gravity, drum diameter)
    checks_per_revolution: int       # in-deck guard evaluations per drum revolution
    checkpoints_per_revolution: float  # restart files written while the drum turns


# the studies around a base profile (granmix/accuracy.py): `accuracy` prices each fidelity knob,
# `switches` shows what each of the DEM's deviations from the paper's model changes, `cohesion`
# sets full cohesion against the scaling rule, `engines` runs the same scenes on every engine
# (README: Studies)
STUDIES = ("accuracy", "switches", "cohesion", "engines")
# what results/ holds besides one folder per case (Snakefile, rules/, report.py)
RESULTS_ENTRIES = frozenset({"sims", "logs", "figures", *STUDIES})


@dataclass(frozen=True)
class Study:
    """Knobs varied one at a time around a base profile, on dry/wet pairs (README: Studies)."""
    name: str                              # one of STUDIES: its config section and results folder
    base: str                              # profile the ladder is built around
    pairs: tuple[tuple[str, str], ...]     # (dry case, wet case)
    ladder: dict[str, tuple]               # profile key -> values tried
    combos: tuple[dict, ...] = ()          # knobs changed together (e.g. drum size with cohesion rule)
    common: dict = field(default_factory=dict)   # knobs set on every point, the base too


@dataclass(frozen=True)
class Experiment:
    drum_radius: float        # m
    omega: float              # rad/s

    @property
    def froude(self) -> float:
        return self.omega ** 2 * self.drum_radius / 9.81


@dataclass
class Config:
    fidelity: str
    experiment: Experiment
    contact: Contact
    analysis: Analysis
    guards: Guards
    cases: dict[str, Case]
    studies: dict[str, Study]              # the configured ones of STUDIES, by name
    profiles: dict[str, Profile]
    sim_of: dict[str, str] = field(default_factory=dict)

    @property
    def profile(self) -> Profile:
        return self.profiles[self.fidelity]

    def with_profile(self, **changes) -> "Config":
        """This config with its running profile's fields changed: the what-if scenes of
        `estimate`'s resolving cost and of the bed-load refusal's E."""
        return replace(self, profiles=self.profiles | {self.fidelity: replace(self.profile, **changes)})

    def sims(self) -> list[str]:
        """Distinct simulations, in config order: cases with the same physics share one."""
        return list(dict.fromkeys(self.sim_of.values()))

    def replicates(self, sim: str) -> list[str]:
        """The runs of one simulation, one per packing seed: `sim` itself (seed), then
        `sim+r2` (seed + 1), ... ('+' is in no case name, so the run id parses back)."""
        return [sim] + [f"{sim}{REPLICATE_MARK}{k}" for k in range(2, self.profile.replicates + 1)]

    def runs(self) -> list[str]:
        """Every run of the configured profile: each simulation times its replicates."""
        return [run for sim in self.sims() for run in self.replicates(sim)]

    def wet_cases(self) -> list[str]:
        return [n for n, c in self.cases.items() if c.wet]

    def engine_of(self, run: str) -> str:
        """The engine that runs a simulation (or one replicate of it): its case's, else the profile's."""
        return self.cases[split_run(run)[0]].engine or self.profile.engine


# --------------------------------------------------------------------------
# validation helpers: each raises one line naming where and what


_SHOW = reprlib.Repr()
_SHOW.maxstring = 60
_SHOW.maxother = 60
_SHOW.maxlong = 40
_SHOW.maxlevel = 3
_SHOW.maxlist = _SHOW.maxtuple = _SHOW.maxset = 6
_SHOW.maxdict = 4


def _show(v: Any) -> str:
    """A value as a message shows it: repr (so every line break is escaped), bounded length."""
    try:
        return _SHOW.repr(v)
    except Exception:                    # an int of more than 4300 digits has no repr
        if isinstance(v, int):
            return f"<a number of about {int(v.bit_length() * math.log10(2)) + 1} digits>"
        return f"<{type(v).__name__}>"


def _key(k: Any) -> str:
    """A mapping key as a message shows it: plain when it is a plain name, else repr."""
    return k if isinstance(k, str) and PROFILE_NAME_RE.fullmatch(k) and k.strip(".") else _show(k)


def _where(section: str, key: str) -> str:
    return f"config.yaml: {section}: {key}"


def _name(v: Any, where: str, what: str, regex=NAME_RE, chars: str = NAME_CHARS) -> str:
    """A case, liquid or profile name (or a reference to one): ints become strings."""
    if isinstance(v, int) and not isinstance(v, bool) and abs(v) < 10 ** 18:
        v = str(v)                       # `3:` in YAML is a case named "3"
    if not isinstance(v, str):
        raise ConfigError(f"{where}: a {what} must be a string, got {type(v).__name__}"
                          + (" (quote it)" if isinstance(v, (int, float)) and not isinstance(v, bool) else ""))
    if not regex.fullmatch(v) or not v.strip("."):
        raise ConfigError(f"{where}: not a valid {what} ({chars})")
    return v


def _named(d: dict, section: str, what: str, regex=NAME_RE, chars: str = NAME_CHARS) -> dict[str, Any]:
    """The mapping `d` (cases, liquids, profiles) with its keys checked as names."""
    out: dict[str, Any] = {}
    given: dict[str, Any] = {}
    for k, v in d.items():
        n = _name(k, f"config.yaml: {section}: {_key(k)}", what, regex, chars)
        if n in out:
            raise ConfigError(f"config.yaml: {section}: {n}: given twice (as {_show(given[n])} and {_show(k)})")
        out[n], given[n] = v, k
    return out


def _ref(d: dict, key: str, section: str, what: str, regex=NAME_RE, chars: str = NAME_CHARS) -> str | None:
    """A reference by name (liquid, dry_partner): None when absent or null."""
    v = d.get(key)
    if v is None:
        return None
    return _name(v, f"{_where(section, key)} = {_show(v)}", what, regex, chars)


# the paper's units of config.yaml, named when a value is out of range (a value in SI is the
# likely slip: 0.0005 for a 0.5 mm radius, 2500 for 2.5 g/cm^3)
UNIT_OF_SUFFIX = {"_mm": "in mm, not m", "_g_cm3": "in g/cm^3, not kg/m^3", "_deg": "in degrees, not radians"}


def _num(d: dict, key: str, section: str, *, lo=None, hi=None, lo_open=False, hi_open=False,
         integer=False, default: Any = ..., allow_none=False, where=None, reason: str | None = None):
    at = (where or _where)(section, key)
    if key not in d:
        if default is ...:
            raise ConfigError(f"{at} is missing")
        return default
    v = d[key]
    if v is None and allow_none:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{at} = {_show(v)}: must be a number")
    if isinstance(v, float) and not math.isfinite(v):
        raise ConfigError(f"{at} = {_show(v)}: must be finite")
    if integer and isinstance(v, float) and not v.is_integer():
        raise ConfigError(f"{at} = {_show(v)}: must be a whole number")
    unit = next((u for suffix, u in UNIT_OF_SUFFIX.items() if str(key).endswith(suffix)), None)
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise ConfigError(f"{at} = {_show(v)}: must be {'>' if lo_open else '>='} {lo}"
                          + (f" ({unit})" if unit else ""))
    if hi is not None and (v >= hi if hi_open else v > hi):
        raise ConfigError(f"{at} = {_show(v)}: must be {'<' if hi_open else '<='} {hi}"
                          + (f" ({reason})" if reason else f" ({unit})" if unit else ""))
    try:
        return int(v) if integer else float(v)
    except OverflowError:                # an int beyond any float, with no upper bound
        raise ConfigError(f"{at} = {_show(v)}: must be finite") from None


def _mapping(d: Any, section: str) -> dict:
    if not isinstance(d, dict):
        raise ConfigError(f"config.yaml: {section}: must be a mapping, got {type(d).__name__}")
    return d


def _no_unknown(d: dict, allowed: set[str], section: str, hint: str = "") -> None:
    extra = sorted((k for k in d if k not in allowed), key=lambda k: (not isinstance(k, str), _show(k)))
    if extra:
        k = _key(extra[0])
        raise ConfigError(f"{_where(section, k)}: unknown key ({hint.format(key=k)}"
                          f"allowed: {', '.join(sorted(allowed))})")


def _list(v: Any, where: str, what: str) -> list:
    if v is None:
        return []
    if not isinstance(v, list):
        raise ConfigError(f"{where} = {_show(v)}: must be a list of {what}")
    return v


CASE_KEYS = set(_DEFS["case"]["properties"])
PROFILE_KEYS = set(_DEFS["profile"]["properties"])
TOP_KEYS = set(SCHEMA["properties"])
CAPILLARY_MODELS = _enum("profile", "capillary")
COHESION_RULES = _enum("profile", "cohesion_rule")
CONTACT_STYLES = _enum("profile", "contact_style")
ENGINES = _enum("profile", "engine")          # the engines registry's names (tested)
BRIDGE_VOLUMES = _enum("profile", "bridge_volume")
WETTING_RULES = _enum("profile", "wetting_rule")


def _flag(d: dict, key: str, section: str, default: bool) -> bool:
    v = d.get(key, default)
    if not isinstance(v, bool):
        raise ConfigError(f"{_where(section, key)} = {_show(v)}: must be true or false")
    return v
FROUDE_RANGE = (_DEFS["profile"]["properties"]["froude"]["minimum"], _DEFS["profile"]["properties"]["froude"]["maximum"])


def _mixing_measures() -> list[str]:
    from .mixing import measure_names        # numpy only; the registry lives with the analysis
    return measure_names(cells=True, floor=True)


def _choice(d: dict, key: str, section: str, allowed: tuple, default: str) -> str:
    v = d.get(key, default)
    if not (isinstance(v, str) and v in allowed):
        raise ConfigError(f"{_where(section, key)} = {_show(v)}: must be one of {', '.join(allowed)}")
    return v
# every IS measure the analysis computes (granmix.mixing.MEASURES is the registry; the verdict
# may use any of them except the floors, which are no measure of the bed); the schema's
# verdict_measure choices are these (tested)
IS_MEASURES = tuple(n for n in _mixing_measures() if not n.endswith("_floor"))


def _field(d: dict, key: str, section: str, definition: str, where=None) -> Any:
    """d[key] checked against the schema's `definition` (its range, type, choices, default),
    or that default when absent; one line naming where, as every check here."""
    spec = _DEFS[definition]
    p = spec["properties"][key]
    required = key in spec.get("required", ())
    if key not in d and not required:
        return p.get("default")
    if "enum" in p:
        return _choice(d, key, section, tuple(p["enum"]), p.get("default"))
    types = p["type"] if isinstance(p["type"], list) else [p["type"]]
    if types == ["boolean"]:
        return _flag(d, key, section, p.get("default"))
    return _num(d, key, section, lo=p.get("minimum", p.get("exclusiveMinimum")), lo_open="exclusiveMinimum" in p,
                hi=p.get("maximum", p.get("exclusiveMaximum")), hi_open="exclusiveMaximum" in p,
                integer="integer" in types, allow_none="null" in types, where=where, reason=p.get("x-reason"))


def _particles(d: dict, sec: str, where=None) -> tuple[Particle, Particle]:
    """Radii, densities and wetting angles (paper units in `d`), the ranges of every case."""
    parts = []
    for i in (1, 2):
        r = _field(d, f"R{i}_mm", sec, "case", where)
        rho = _field(d, f"rho{i}_g_cm3", sec, "case", where)
        th = _field(d, f"theta{i}_deg", sec, "case", where)
        parts.append(Particle(r * MM, rho * G_CM3, None if th is None else th * DEG))
    return parts[0], parts[1]


def _surface_tension(d: dict, sec: str, where=None) -> float:
    """N/m: from liquid helium (about 1e-4) to molten metals (about 1)."""
    return _field(d, "surface_tension_N_m", sec, "liquid", where)


def _check_ratio(parts: tuple[Particle, Particle], sec: str) -> None:
    """R_large / R_small <= 20: every particle's bridge partner slots grow as the ratio squared
    (max_bridges_per_particle: about 2400 at 20) and the count of small particles as its cube."""
    big, small = (2, 1) if parts[1].radius >= parts[0].radius else (1, 2)
    ratio = parts[big - 1].radius / parts[small - 1].radius
    if ratio > MAX_RADII_RATIO:
        raise ConfigError(f"{_where(sec, f'R{big}_mm')} = {parts[big - 1].radius / MM:g}: "
                          f"R{big}_mm / R{small}_mm = {ratio:.3g}: must be <= {MAX_RADII_RATIO:g} (bridge "
                          "partner slots per particle grow as the ratio squared, the small particles' "
                          "count as its cube)")


def pair(values: dict, gamma: Any, section: str = "classify", where=None) -> Case:
    """A wet pair given outside config.yaml (`python -m granmix classify --R1 ...`), validated
    by the very rules of a config case: `values` holds R1_mm, R2_mm, rho1_g_cm3, rho2_g_cm3,
    theta1_deg, theta2_deg (paper units), `gamma` the surface tension in N/m;
    `where(section, key)` says how a message names a key (default: as config.yaml would)."""
    at = where or _where
    parts = _particles(values, section, where)
    for i, p in enumerate(parts, 1):
        if p.contact_angle is None:
            raise ConfigError(f"{at(section, f'theta{i}_deg')} is missing: a wet pair needs both wetting angles")
    st = _surface_tension({"surface_tension_N_m": gamma}, section, where)
    return Case(section, parts, Liquid("given", st, 0.0), None)


def _case(name: str, d: dict, liquids: dict[str, Liquid]) -> Case:
    sec = f"case {name}"
    d = _mapping(d, sec)
    _no_unknown(d, CASE_KEYS, sec)
    parts = _particles(d, sec)
    _check_ratio(parts, sec)
    has_th = [p.contact_angle is not None for p in parts]
    liq_name = _ref(d, "liquid", sec, "liquid name")
    if any(has_th) and not all(has_th):
        missing = "theta2_deg" if has_th[0] else "theta1_deg"
        raise ConfigError(f"{_where(sec, missing)} is missing: a wet case needs both wetting angles")
    if all(has_th) and liq_name is None:
        raise ConfigError(f"{_where(sec, 'liquid')} is missing: wetting angles are given but no liquid")
    if liq_name is not None and not all(has_th):
        raise ConfigError(f"{_where(sec, 'theta1_deg')} is missing: liquid {liq_name!r} needs wetting angles")
    liquid = None
    if liq_name is not None:
        if liq_name not in liquids:
            raise ConfigError(f"{_where(sec, 'liquid')} = {liq_name!r}: not defined under liquids "
                              f"(have: {', '.join(liquids) or 'none'})")
        liquid = liquids[liq_name]
    partner = _ref(d, "dry_partner", sec, "case name")
    if liquid is not None and partner is None:
        raise ConfigError(f"{_where(sec, 'dry_partner')} is missing: a wet case is judged against a dry one")
    if liquid is None and partner is not None:
        raise ConfigError(f"{_where(sec, 'dry_partner')}: only wet cases have a dry partner")
    cap = None
    if "capillary" in d:
        if liquid is None:
            raise ConfigError(f"{_where(sec, 'capillary')}: only wet cases have a capillary model")
        cap = _field(d, "capillary", sec, "case")
    engine = _field(d, "engine", sec, "case")
    return Case(name, (parts[0], parts[1]), liquid, partner, cap, engine)


def _profile(name: str, d: dict) -> Profile:
    sec = f"profile {name}"
    d = _mapping(d, sec)
    _no_unknown(d, PROFILE_KEYS, sec)
    def f(key):
        return _field(d, key, sec, "profile")
    froude, rpm = f("froude"), f("rpm")
    if froude is not None and rpm is not None:
        raise ConfigError(f"{_where(sec, 'rpm')}: give either froude or rpm, not both")
    spread = f("size_spread")
    slab = f("slab_depth_in_large_d")
    if slab < 2 * (1 + spread):
        raise ConfigError(f"{_where(sec, 'slab_depth_in_large_d')} = {slab:g}: must be >= "
                          f"{2 * (1 + spread):.3g} (2 x (1 + size_spread)): a thinner periodic slab "
                          "wedges particles between a neighbour and its own periodic image")
    revs, cap, step = f("revolutions"), f("revolutions_cap"), f("revolutions_step")
    if cap and cap < revs:
        raise ConfigError(f"{_where(sec, 'revolutions_cap')} = {cap:g}: must be 0 (every run exactly "
                          f"`revolutions` long) or at least revolutions ({revs:g})")
    if cap > revs and not step:
        raise ConfigError(f"{_where(sec, 'revolutions_step')}: must be > 0 with revolutions_cap ({cap:g}) "
                          f"above revolutions ({revs:g}): how much longer a run without a plateau gets")
    rule, bond_cap = f("cohesion_rule"), f("bond_number_cap")
    if rule == "bond" and bond_cap is None:
        raise ConfigError(f"{_where(sec, 'bond_number_cap')}: required with cohesion_rule bond (the largest "
                          "Bond number a pair of the case may keep)")
    if rule != "bond" and bond_cap is not None:
        raise ConfigError(f"{_where(sec, 'bond_number_cap')} = {bond_cap:g}: only means something with "
                          f"cohesion_rule bond (here {rule})")
    return Profile(
        name=name,
        drum_diameter_in_large_d=f("drum_diameter_in_large_d"),
        min_particles=f("min_particles"),
        slab_depth_in_large_d=slab,
        youngs_modulus=f("youngs_modulus_Pa"),
        timestep_fraction=f("timestep_fraction"),
        steps_per_collision=f("steps_per_collision"),
        revolutions=f("revolutions"),
        froude=froude,
        rpm=rpm,
        dumps_per_revolution=f("dumps_per_revolution"),
        settle_s=f("settle_s"),
        packing_fraction=f("packing_fraction"),
        size_spread=spread,
        cohesion_scale=f("cohesion_scale"),
        cohesion_rule=rule,
        bond_number_cap=bond_cap,
        contact_style=f("contact_style"),
        capillary=f("capillary"),
        seed=f("seed"),
        mpi_ranks=f("mpi_ranks"),
        engine=f("engine"),
        plumbing_only=f("plumbing_only"),
        max_particles=f("max_particles"),
        bridge_volume=f("bridge_volume"),
        bridge_viscosity=f("bridge_viscosity"),
        wetting_rule=f("wetting_rule"),
        youngs_modulus_rule=f("youngs_modulus_rule"),
        replicates=f("replicates"),
        run_unresolved=f("run_unresolved"),
        affordable_particles=f("affordable_particles"),
        revolutions_cap=cap,
        revolutions_step=step,
    )


def _case_ref(v: Any) -> Any:
    return str(v) if isinstance(v, int) and not isinstance(v, bool) and abs(v) < 10 ** 18 else v


def _knob_value(v: Any, where: str) -> Any:
    """A value the ladder tries: a number, null or a name (it becomes part of a profile name)."""
    if v is None or isinstance(v, bool) or (isinstance(v, float)):
        return v
    if isinstance(v, int):
        if abs(v) > 10 ** 300:
            raise ConfigError(f"{where} = {_show(v)}: must be finite")
        return v
    if isinstance(v, str) and PROFILE_NAME_RE.fullmatch(v):
        return v
    raise ConfigError(f"{where} = {_show(v)}: each value must be a number or a name ({PROFILE_NAME_CHARS})")


def _study(name: str, d, cases: dict, profiles: dict) -> Study | None:
    if d is None:
        return None
    d = _mapping(d, name)
    _no_unknown(d, {"base", "pairs", "ladder", "combos", "common"}, name)
    base = _case_ref(d.get("base"))
    if not isinstance(base, str) or base not in profiles:
        raise ConfigError(f"config.yaml: {name}: base = {_show(base)}: no such profile")
    pairs = []
    for k, pr in enumerate(_list(d.get("pairs"), f"config.yaml: {name}: pairs", "[dry case, wet case]")):
        names = [_case_ref(p) for p in pr] if isinstance(pr, list) else None
        if not (names and len(names) == 2 and all(isinstance(p, str) and p in cases for p in names)):
            raise ConfigError(f"config.yaml: {name}: pairs[{k}] = {_show(pr)}: must be [dry case, wet case]")
        dry, wet = names
        if cases[dry].wet or not cases[wet].wet or cases[wet].dry_partner != dry:
            raise ConfigError(f"config.yaml: {name}: pairs[{k}] = {_show(pr)}: the wet case's dry_partner "
                              "must be the dry case")
        pairs.append((dry, wet))
    if not pairs:
        raise ConfigError(f"config.yaml: {name}: pairs: give at least one [dry case, wet case]")
    ladder = {}
    for key, values in _mapping(d.get("ladder", {}), f"{name}: ladder").items():
        if key not in PROFILE_KEYS:                 # seed too: another seed measures the noise floor
            raise ConfigError(f"config.yaml: {name}: ladder: {_key(key)}: not a profile knob")
        if not isinstance(values, list) or not values:
            raise ConfigError(f"config.yaml: {name}: ladder: {key} = {_show(values)}: must be a list of values")
        # each value is validated when its profile is built (accuracy.points)
        ladder[key] = tuple(_knob_value(v, f"config.yaml: {name}: ladder: {key}") for v in values)
    combos = []
    for k, combo in enumerate(_list(d.get("combos"), f"config.yaml: {name}: combos", "mappings")):
        if not isinstance(combo, dict) or len(combo) < 2:
            raise ConfigError(f"config.yaml: {name}: combos[{k}] = {_show(combo)}: must map two or more "
                              "profile knobs to values")
        for key, v in combo.items():
            if key not in PROFILE_KEYS or key in ("seed",):
                raise ConfigError(f"config.yaml: {name}: combos[{k}]: {_key(key)}: not a profile knob")
            _knob_value(v, f"config.yaml: {name}: combos[{k}]: {key}")
        combos.append(dict(combo))
    common = {}
    for key, v in _mapping(d.get("common", {}), f"{name}: common").items():
        if key not in PROFILE_KEYS or key in ("seed",):
            raise ConfigError(f"config.yaml: {name}: common: {_key(key)}: not a profile knob")
        common[key] = _knob_value(v, f"config.yaml: {name}: common: {key}")
    return Study(name, base, tuple(pairs), ladder, tuple(combos), common)


def parse(raw: dict, fidelity: str | None = None) -> Config:
    raw = _mapping(raw, "top level")
    _no_unknown(raw, TOP_KEYS, "top level", hint="a key of a config file or of --config {key}=...; ")
    exp_d = _mapping(raw.get("experiment", {}), "experiment")
    _no_unknown(exp_d, set(_DEFS["experiment"]["properties"]), "experiment")
    experiment = Experiment(
        drum_radius=_field(exp_d, "drum_diameter_mm", "experiment", "experiment") * MM / 2,
        omega=_field(exp_d, "rpm", "experiment", "experiment") * 2 * math.pi / 60,
    )
    liquids = {}
    for lname, ld in _named(_mapping(raw.get("liquids", {}), "liquids"), "liquids", "liquid name").items():
        sec = f"liquid {lname}"
        ld = _mapping(ld, sec)
        _no_unknown(ld, set(_DEFS["liquid"]["properties"]), sec)
        liquids[lname] = Liquid(lname, _surface_tension(ld, sec), _field(ld, "viscosity_Pa_s", sec, "liquid"))
    cd = _mapping(raw.get("contact"), "contact")
    _no_unknown(cd, set(_DEFS["contact"]["properties"]), "contact")
    contact = Contact(**{k: _field(cd, k, "contact", "contact") for k in _DEFS["contact"]["properties"]})
    ad = _mapping(raw.get("analysis"), "analysis")
    _no_unknown(ad, set(_DEFS["analysis"]["properties"]), "analysis")
    analysis = Analysis(**{k: _field(ad, k, "analysis", "analysis") for k in _DEFS["analysis"]["properties"]})
    gd = _mapping(raw.get("guards", {}), "guards")
    _no_unknown(gd, set(_DEFS["guards"]["properties"]), "guards")
    guards = Guards(**{k: _field(gd, k, "guards", "guards") for k in _DEFS["guards"]["properties"]})
    cases_raw = _named(_mapping(raw.get("cases"), "cases"), "cases", "case name")
    if not cases_raw:
        raise ConfigError("config.yaml: cases: no cases defined")
    for n in cases_raw:                  # results/{case}/ sits beside the tree's own entries
        if n.lower() in RESULTS_ENTRIES or n.lower().endswith((".csv", ".html", ".json", ".txt")):
            raise ConfigError(f"config.yaml: cases: {n}: a case name may not be one of results/'s own entries "
                              f"({', '.join(sorted(RESULTS_ENTRIES))}) nor look like a file (.csv, .html, ...)")
    cases = {n: _case(n, d, liquids) for n, d in cases_raw.items()}
    for n, c in cases.items():
        if c.dry_partner is None:
            continue
        p = cases.get(c.dry_partner)
        if p is None:
            raise ConfigError(f"{_where(f'case {n}', 'dry_partner')} = {c.dry_partner!r}: no such case")
        if p.wet:
            raise ConfigError(f"{_where(f'case {n}', 'dry_partner')} = {c.dry_partner!r}: that case is wet")
        if p.particles != tuple(Particle(q.radius, q.density, None) for q in c.particles):
            raise ConfigError(f"{_where(f'case {n}', 'dry_partner')} = {c.dry_partner!r}: its particles "
                              "(radii, densities) differ from this case's")
    profiles_raw = _named(_mapping(raw.get("profiles"), "profiles"), "profiles", "profile name",
                          PROFILE_NAME_RE, PROFILE_NAME_CHARS)
    profiles = {n: _profile(n, d) for n, d in profiles_raw.items()}
    for p in profiles.values():          # no froude, no rpm: the experiment's Froude number
        if p.froude is None and p.rpm is None and not FROUDE_RANGE[0] <= experiment.froude <= FROUDE_RANGE[1]:
            raise ConfigError(f"config.yaml: profile {p.name}: froude is missing, and the experiment's "
                              f"{experiment.froude:.3g} (from experiment: rpm, drum_diameter_mm) is outside "
                              f"{FROUDE_RANGE[0]:g}..{FROUDE_RANGE[1]:g}")
    fid = fidelity if fidelity is not None else raw.get("fidelity", "default")
    fid = _name(fid, f"config.yaml: fidelity = {_show(fid)}", "profile name", PROFILE_NAME_RE, PROFILE_NAME_CHARS)
    if fid not in profiles:
        raise ConfigError(f"config.yaml: fidelity = {fid!r}: no such profile (have: {', '.join(profiles)})")
    p = profiles[fid]                  # the profile that runs (others may be a test's or a study's)
    if p.bridge_viscosity:            # the switch must switch something on
        for n, c in cases.items():
            if c.wet and c.capillary_model(p) == "bridge" and c.liquid.viscosity <= 0:
                raise ConfigError(f"config.yaml: case {n}: liquid {c.liquid.name}: viscosity_Pa_s = "
                                  f"{c.liquid.viscosity:g} under profile {p.name}'s bridge_viscosity: true: "
                                  "no viscous force would act; give the liquid its viscosity or switch it off")
    for n, c in cases.items():        # a verdict compares two beds of one engine
        if c.dry_partner and c.engine != cases[c.dry_partner].engine:
            raise ConfigError(f"config.yaml: case {n}: engine = {_show(c.engine)}: its dry partner "
                              f"{c.dry_partner} has engine = {_show(cases[c.dry_partner].engine)}; a wet case "
                              "runs on its partner's engine (set the same on both, or on neither)")
    studies = {n: st for n in STUDIES if (st := _study(n, raw.get(n), cases, profiles)) is not None}
    if "engines" in studies:          # its points set the engine: a case may not override it
        fixed = [c for pair in studies["engines"].pairs for c in pair if cases[c].engine]
        if fixed:
            raise ConfigError(f"config.yaml: case {fixed[0]}: engine = {_show(cases[fixed[0]].engine)}: the "
                              "engines study runs its pairs on every engine; remove the case's engine")
    cfg = Config(fid, experiment, contact, analysis, guards, cases, studies, profiles)
    first: dict[tuple, str] = {}
    for n, c in cases.items():
        cfg.sim_of[n] = first.setdefault(c.physics_key(cfg.profile), n)
    check_particle_budget(cfg)
    return cfg


# --------------------------------------------------------------------------
# scene size without building the scene (granmix/scene.py imports these)


def expected_count(drum_radius: float, case: Case, slab: float, packing: float, spread: float) -> float:
    """Particles in a half-filled drum, equal solid volumes of the two components."""
    return expected_count_of_radii(drum_radius, [p.radius for p in case.particles], slab, packing, spread)


def expected_count_of_radii(drum_radius: float, radii, slab: float, packing: float, spread: float) -> float:
    """expected_count for nominal radii (m): what a derived scene knows of its particles."""
    per_component = 0.5 * packing * 0.5 * math.pi * drum_radius ** 2 * slab
    return sum(per_component / (4 / 3 * math.pi * r ** 3 * (1 + spread ** 2)) for r in radii)


def radius_for_count(n: int, case: Case, slab: float, packing: float, spread: float) -> float:
    """Smallest drum radius whose half-filled bed holds n particles (count grows as R^2)."""
    return math.sqrt(n / expected_count(1.0, case, slab, packing, spread))


def max_bridges_per_particle(radii: tuple[float, float], spread: float) -> int:
    """Partner slots per atom: how many of the smallest spheres can cover the largest one.

    Hexagonal coverage (0.9069) of the sphere of radius R + r by discs of
    radius r, with 25 % headroom for bridges stretched beyond contact.
    """
    big, small = max(radii) * (1 + spread), min(radii) * (1 - spread)
    n = 0.9069 * 4.0 * (big + small) ** 2 / small ** 2
    return int(math.ceil(1.25 * n)) + 4


def scene_size(case: Case, prof: Profile) -> tuple[float, float]:
    """(drum radius, slab depth) in m of the scene scene.derive() builds for this case."""
    r_large = max(p.radius for p in case.particles)
    slab = prof.slab_depth_in_large_d * 2.0 * r_large
    drum_radius = max(prof.drum_diameter_in_large_d * r_large,     # D/2 = n d / 2 = n R
                      radius_for_count(prof.min_particles, case, slab, prof.packing_fraction,
                                       prof.size_spread))
    return drum_radius, slab


def estimated_particles(case: Case, prof: Profile) -> float:
    """The particle count of the case's scene under the profile, nothing allocated."""
    drum_radius, slab = scene_size(case, prof)
    return expected_count(drum_radius, case, slab, prof.packing_fraction, prof.size_spread)


def unaffordable(case: Case, prof: Profile) -> bool:
    """More particles than the profile affords: never built, whatever run_unresolved says
    (that switch simulates scenes below the floor, not scenes above the budget)."""
    return bool(prof.affordable_particles) and estimated_particles(case, prof) > prof.affordable_particles


def check_particle_budget(cfg: Config) -> None:
    """Refuse, for the selected profile, a case whose scene would hold more than max_particles
    particles or, with the bridge model, more than max_particles x PARTNER_SLOTS_PER_PARTICLE
    bridge partner slots (an int per slot per atom in fix property/atom). A case above the
    profile's affordable_particles is never built, so it is not refused either."""
    prof = cfg.profile
    for name, case in cfg.cases.items():
        n = estimated_particles(case, prof)
        if unaffordable(case, prof):
            continue                      # not affordable here: `unresolved`, never built
        radii = tuple(p.radius for p in case.particles)
        ratio = max(radii) / min(radii)
        where = f"config.yaml: case {name}: profile {prof.name}"
        if n > prof.max_particles:
            raise ConfigError(f"{where}: about {n:.0f} particles > max_particles {prof.max_particles} "
                              f"(radii ratio {ratio:.3g}): shrink the drum or raise max_particles knowingly")
        if case.capillary_model(prof) == "bridge":
            slots = max_bridges_per_particle(radii, prof.size_spread)
            budget = prof.max_particles * PARTNER_SLOTS_PER_PARTICLE
            if n * slots > budget:
                raise ConfigError(f"{where}: bridge partner lists of about {n:.0f} particles x {slots} slots "
                                  f"({n * slots * 4 / 1e9:.2g} GB; radii ratio {ratio:.3g}) > max_particles x "
                                  f"{PARTNER_SLOTS_PER_PARTICLE} = {budget} slots: shrink the drum or raise "
                                  "max_particles knowingly")


# --------------------------------------------------------------------------
# YAML: strict loading of one file, and Snakemake's merge of several

# YAML 1.2 floats: PyYAML's 1.1 rules read 2.0e5 (no exponent sign) as a string
_YAML12_FLOAT = r"""(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                 |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                 |\.[0-9_]+(?:[eE][-+][0-9]+)?
                 |[-+]?\.(?:inf|Inf|INF)
                 |\.(?:nan|NaN|NAN))"""
_FLOAT_RE = re.compile(_YAML12_FLOAT, re.X)
_INT_RE = re.compile(r"[-+]?[0-9]+")


class _DuplicateKey(yaml.YAMLError):
    def __init__(self, key: Any, line: int):
        super().__init__(f"line {line}: duplicate key {_show(key)}")
        self.key, self.line = key, line


class _Loader(yaml.SafeLoader):
    """YAML 1.2 floats (see _YAML12_FLOAT); a key given twice in one mapping is an error,
    not a silent overwrite (keys brought in by a `<<` merge may still be overridden)."""

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: set = set()
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    dup = key in seen
                except TypeError:        # unhashable: the base constructor says so
                    continue
                if dup:
                    raise _DuplicateKey(key, key_node.start_mark.line + 1)
                seen.add(key)
        return super().construct_mapping(node, deep)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float", re.compile(rf"^{_YAML12_FLOAT}$", re.X), list("-+0123456789."))


def load_raw(path: str | Path = "config.yaml") -> Any:
    """One YAML file as Python values; any problem is a ConfigError naming the file."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as e:
        raise ConfigError(f"{path}: cannot read: {e.strerror or e}") from None
    except (UnicodeDecodeError, ValueError) as e:
        raise ConfigError(f"{path}: cannot read: {'not UTF-8 text' if isinstance(e, UnicodeDecodeError) else e}") \
            from None
    try:
        return yaml.load(text, Loader=_Loader)
    except _DuplicateKey as e:
        raise ConfigError(f"{path}: {e}") from None
    except yaml.MarkedYAMLError as e:
        mark = e.problem_mark or e.context_mark
        line = f"line {mark.line + 1}: " if mark is not None else ""
        raise ConfigError(f"{path}: {line}not valid YAML: {e.problem or e.context or 'syntax error'}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not valid YAML: {(str(e).splitlines() or [type(e).__name__])[0]}") from None
    except RecursionError:
        raise ConfigError(f"{path}: not valid YAML: nested too deeply") from None
    except Exception as e:               # a value PyYAML cannot build: 2001-13-45, a 5000-digit int
        raise ConfigError(f"{path}: not valid YAML: {type(e).__name__}: {e}") from None


def load(path: str | Path = "config.yaml", fidelity: str | None = None) -> Config:
    return parse(load_raw(path), fidelity)


def _merge(base: dict, over: Any, where: str, _path: tuple = ()) -> dict:
    """Snakemake's update_config: mappings merge key by key, any other value replaces.
    Builds fresh mappings and copies lists, so nothing is shared with the inputs."""
    for k, v in over.items():
        if isinstance(v, dict):
            if id(v) in _path:
                raise ConfigError(f"{where}: {_key(k)}: a mapping that contains itself (YAML anchor loop)")
            cur = base.get(k)
            base[k] = _merge(cur if isinstance(cur, dict) else {}, v, where, _path + (id(v),))
        else:
            try:
                base[k] = copy.deepcopy(v)
            except RecursionError:
                raise ConfigError(f"{where}: {_key(k)}: nested too deeply") from None
    return base


def _yaml12_number(s: str) -> Any:
    """A --config string as the YAML 1.2 file loader would read it: a float or a decimal int."""
    try:
        if _FLOAT_RE.fullmatch(s):
            t = s.replace("_", "").lower()
            if t.lstrip("+-") == ".inf":
                return -math.inf if t.startswith("-") else math.inf
            return math.nan if t == ".nan" else float(t)
        if _INT_RE.fullmatch(s):
            return int(s)
    except ValueError:                   # "._", or an int of more than 4300 digits
        pass
    return s


def _from_command_line(v: Any, depth: int = 0) -> Any:
    if depth > 100:
        raise ConfigError("--config: a value nested more than 100 deep")
    if isinstance(v, str):
        return _yaml12_number(v)
    if isinstance(v, dict) or (hasattr(v, "items") and hasattr(v, "keys")):
        return {k: _from_command_line(x, depth + 1) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_from_command_line(x, depth + 1) for x in v]
    return v


def load_workflow(configfiles, overrides, replace_default: bool = False,
                  default: str | Path = "config.yaml") -> tuple[dict, list[str]]:
    """The raw config Snakemake would build, every file read by the strict loader.

    Start from `default` (skipped with `replace_default`, Snakemake's
    --replace-workflow-config, or when it does not exist and `configfiles` are given),
    merge every file of `configfiles` (--configfile) in order, mappings key by key, other
    values replaced, then `overrides` (--config k=v, as Snakemake parsed them). Strings in
    `overrides` that are YAML 1.2 numbers ("1.0e6", "500": Snakemake reads nested values as
    strings) become numbers. `overrides["config_file"]` (the older `--config config_file=F`)
    replaces `default`. Returns (merged raw config, files read); parse() validates it.
    """
    overrides = dict(overrides or {})
    if "config_file" in overrides:
        cf = overrides.pop("config_file")
        if not isinstance(cf, (str, Path)) or not str(cf):
            raise ConfigError(f"--config config_file = {_show(cf)}: must be a file name")
        default = cf
    if isinstance(configfiles, (str, Path)):
        configfiles = [configfiles]
    files = [str(f) for f in (configfiles or [])]
    if not replace_default and (not files or Path(default).exists()):
        files.insert(0, str(default))
    merged: dict = {}
    for f in files:
        raw = load_raw(f)
        if not isinstance(raw, dict):
            raise ConfigError(f"{f}: top level: must be a mapping of config keys, got {type(raw).__name__}")
        _merge(merged, raw, f)
    _merge(merged, _from_command_line(overrides), "--config")
    return merged, files


def named_after(err: ConfigError, files: list[str]) -> ConfigError:
    """The error as it names the config it is about. Validation says `config.yaml:`; when
    another base file or --configfile files were merged, the line names them all ("config.yaml
    + pair.yaml: case g1: ..."): a key set in an override is looked for there too."""
    label = " + ".join(str(f) for f in files) or "config.yaml"
    msg = str(err)
    if label != "config.yaml" and msg.startswith("config.yaml:"):
        return ConfigError(label + msg[len("config.yaml"):])
    return err


def to_jsonable(obj) -> Any:
    return asdict(obj)
