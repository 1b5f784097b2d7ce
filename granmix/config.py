"""Load and validate config.yaml, and convert it to SI.

This is the only place where paper units (mm, g/cm^3, degrees) become SI:
everything downstream of `load()` is SI. A bad value raises ConfigError with
one line that names the case (or section) and the key, before any simulation.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field, asdict
from pathlib import Path
from typing import Any

import yaml

MM = 1e-3
G_CM3 = 1e3
DEG = math.pi / 180.0


class ConfigError(ValueError):
    """One-line, user-facing description of a bad config value."""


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

    @property
    def wet(self) -> bool:
        return self.liquid is not None

    def physics_key(self) -> tuple:
        """What makes two cases the same simulation (names do not)."""
        return (self.particles, self.liquid, self.capillary)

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
    cohesion_rule: str        # "none", or "drum": also x D_sim / D_experiment (keeps Bo_g d / D)
    contact_style: str        # "granular" (Hertz-Mindlin, the default) or "hertz_history" (dry only)
    capillary: str
    seed: int
    mpi_ranks: int = 1        # >1: the simulate rule asks for this many cores; the deck tiles them by RCB


@dataclass(frozen=True)
class Analysis:
    radial_bins: int
    sector_bins: int
    min_cell_particles: int
    average_last_fraction: float
    verdict_measure: str
    verdict_sigma: float


@dataclass(frozen=True)
class Guards:
    """Numerical-health limits every run is held to (README: Guards)."""
    max_overlap_fraction: float      # of the smaller radius of a pair
    energy_factor: float             # KE limit in units of M g D (bed mass, gravity, drum diameter)
    checks_per_revolution: int       # in-deck guard evaluations per drum revolution
    checkpoints_per_revolution: float  # restart files written while the drum turns


@dataclass(frozen=True)
class Accuracy:
    """The fidelity ladder (issue: what accuracy costs): knobs varied one at a time."""
    base: str                              # profile the ladder is built around
    pairs: tuple[tuple[str, str], ...]     # (dry case, wet case)
    ladder: dict[str, tuple]               # profile key -> values tried
    combos: tuple[dict, ...] = ()          # knobs changed together (e.g. drum size with cohesion rule)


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
    accuracy: Accuracy | None
    profiles: dict[str, Profile]
    sim_of: dict[str, str] = field(default_factory=dict)

    @property
    def profile(self) -> Profile:
        return self.profiles[self.fidelity]

    def sims(self) -> list[str]:
        """Distinct simulations, in config order: cases with the same physics share one."""
        return list(dict.fromkeys(self.sim_of.values()))

    def wet_cases(self) -> list[str]:
        return [n for n, c in self.cases.items() if c.wet]


# --------------------------------------------------------------------------
# validation helpers: each raises one line naming where and what


def _where(section: str, key: str) -> str:
    return f"config.yaml: {section}: {key}"


def _num(d: dict, key: str, section: str, *, lo=None, hi=None, lo_open=False,
         integer=False, default: Any = ..., allow_none=False):
    if key not in d:
        if default is ...:
            raise ConfigError(f"{_where(section, key)} is missing")
        return default
    v = d[key]
    if v is None and allow_none:
        return None
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise ConfigError(f"{_where(section, key)} = {v!r}: must be a number")
    if integer and int(v) != v:
        raise ConfigError(f"{_where(section, key)} = {v!r}: must be a whole number")
    if not math.isfinite(v):
        raise ConfigError(f"{_where(section, key)} = {v!r}: must be finite")
    if lo is not None and (v <= lo if lo_open else v < lo):
        raise ConfigError(f"{_where(section, key)} = {v!r}: must be {'>' if lo_open else '>='} {lo}")
    if hi is not None and v > hi:
        raise ConfigError(f"{_where(section, key)} = {v!r}: must be <= {hi}")
    return int(v) if integer else float(v)


def _mapping(d: Any, section: str) -> dict:
    if not isinstance(d, dict):
        raise ConfigError(f"config.yaml: {section}: must be a mapping, got {type(d).__name__}")
    return d


def _no_unknown(d: dict, allowed: set[str], section: str) -> None:
    extra = sorted(set(d) - allowed)
    if extra:
        raise ConfigError(f"{_where(section, extra[0])}: unknown key (allowed: {', '.join(sorted(allowed))})")


CASE_KEYS = {"R1_mm", "R2_mm", "rho1_g_cm3", "rho2_g_cm3", "theta1_deg", "theta2_deg",
             "liquid", "dry_partner", "capillary"}
PROFILE_KEYS = {"drum_diameter_in_large_d", "min_particles", "slab_depth_in_large_d", "youngs_modulus_Pa",
                "timestep_fraction", "steps_per_collision", "revolutions", "froude", "rpm", "dumps_per_revolution",
                "settle_s", "packing_fraction", "size_spread", "cohesion_scale", "cohesion_rule", "contact_style",
                "capillary", "mpi_ranks",
                "seed"}
CAPILLARY_MODELS = ("bridge", "table")
COHESION_RULES = ("none", "drum")
CONTACT_STYLES = ("granular", "hertz_history")


def _choice(d: dict, key: str, section: str, allowed: tuple, default: str) -> str:
    v = d.get(key, default)
    if v not in allowed:
        raise ConfigError(f"{_where(section, key)} = {v!r}: must be one of {', '.join(allowed)}")
    return v
IS_MEASURES = ("IS_radial", "IS_sector", "IS_polar")


def _case(name: str, d: dict, liquids: dict[str, Liquid]) -> Case:
    sec = f"case {name}"
    d = _mapping(d, sec)
    _no_unknown(d, CASE_KEYS, sec)
    parts = []
    for i in (1, 2):
        r = _num(d, f"R{i}_mm", sec, lo=0.01, hi=50.0)
        rho = _num(d, f"rho{i}_g_cm3", sec, lo=0.1, hi=25.0)
        th = _num(d, f"theta{i}_deg", sec, lo=0.0, hi=90.0, default=None, allow_none=True)
        if th is not None and th >= 90.0:
            raise ConfigError(f"{_where(sec, f'theta{i}_deg')} = {th}: must be < 90 (a non-wetting "
                              "surface forms no pendular bridge; leave the case dry)")
        parts.append(Particle(r * MM, rho * G_CM3, None if th is None else th * DEG))
    has_th = [p.contact_angle is not None for p in parts]
    liq_name = d.get("liquid")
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
    partner = d.get("dry_partner")
    if liquid is not None and partner is None:
        raise ConfigError(f"{_where(sec, 'dry_partner')} is missing: a wet case is judged against a dry one")
    if liquid is None and partner is not None:
        raise ConfigError(f"{_where(sec, 'dry_partner')}: only wet cases have a dry partner")
    if partner is not None and not isinstance(partner, str):
        raise ConfigError(f"{_where(sec, 'dry_partner')} = {partner!r}: must be a case name")
    cap = None
    if "capillary" in d:
        if liquid is None:
            raise ConfigError(f"{_where(sec, 'capillary')}: only wet cases have a capillary model")
        cap = _choice(d, "capillary", sec, CAPILLARY_MODELS, None)
    return Case(name, (parts[0], parts[1]), liquid, partner, cap)


def _profile(name: str, d: dict) -> Profile:
    sec = f"profile {name}"
    d = _mapping(d, sec)
    _no_unknown(d, PROFILE_KEYS, sec)
    froude = _num(d, "froude", sec, lo=1e-5, hi=0.5, default=None, allow_none=True)
    rpm = _num(d, "rpm", sec, lo=0.01, hi=600.0, default=None, allow_none=True)
    if froude is not None and rpm is not None:
        raise ConfigError(f"{_where(sec, 'rpm')}: give either froude or rpm, not both")
    spread = _num(d, "size_spread", sec, lo=0.0, hi=0.3, default=0.0)
    slab = _num(d, "slab_depth_in_large_d", sec, lo=1.0, hi=100.0)
    if slab < 2 * (1 + spread):
        raise ConfigError(f"{_where(sec, 'slab_depth_in_large_d')} = {slab:g}: must be >= "
                          f"{2 * (1 + spread):.3g} (2 x (1 + size_spread)): a thinner periodic slab "
                          "wedges particles between a neighbour and its own periodic image")
    cap = _choice(d, "capillary", sec, CAPILLARY_MODELS, "bridge")
    return Profile(
        name=name,
        drum_diameter_in_large_d=_num(d, "drum_diameter_in_large_d", sec, lo=6.0, hi=1000.0),
        min_particles=_num(d, "min_particles", sec, lo=0, hi=10_000_000, integer=True, default=0),
        slab_depth_in_large_d=slab,
        youngs_modulus=_num(d, "youngs_modulus_Pa", sec, lo=1e4, hi=1e12),
        timestep_fraction=_num(d, "timestep_fraction", sec, lo=0.0, hi=1.0, lo_open=True),
        steps_per_collision=_num(d, "steps_per_collision", sec, lo=1.0, hi=1000.0, default=10.0),
        revolutions=_num(d, "revolutions", sec, lo=0.0, hi=1000.0, lo_open=True),
        froude=froude,
        rpm=rpm,
        dumps_per_revolution=_num(d, "dumps_per_revolution", sec, lo=1, hi=10000, integer=True),
        settle_s=_num(d, "settle_s", sec, lo=0.0, hi=100.0, lo_open=True),
        packing_fraction=_num(d, "packing_fraction", sec, lo=0.3, hi=0.64),
        size_spread=spread,
        cohesion_scale=_num(d, "cohesion_scale", sec, lo=0.0, hi=100.0, default=1.0),
        cohesion_rule=_choice(d, "cohesion_rule", sec, COHESION_RULES, "none"),
        contact_style=_choice(d, "contact_style", sec, CONTACT_STYLES, "granular"),
        capillary=cap,
        seed=_num(d, "seed", sec, lo=1, hi=2**31 - 1, integer=True, default=1),
        mpi_ranks=_num(d, "mpi_ranks", sec, lo=1, hi=4096, integer=True, default=1),
    )


def _accuracy(d, cases: dict, profiles: dict) -> Accuracy | None:
    if d is None:
        return None
    d = _mapping(d, "accuracy")
    _no_unknown(d, {"base", "pairs", "ladder", "combos"}, "accuracy")
    base = d.get("base")
    if base not in profiles:
        raise ConfigError(f"config.yaml: accuracy: base = {base!r}: no such profile")
    pairs = []
    for k, pr in enumerate(d.get("pairs") or []):
        if not (isinstance(pr, list) and len(pr) == 2 and all(p in cases for p in pr)):
            raise ConfigError(f"config.yaml: accuracy: pairs[{k}] = {pr!r}: must be [dry case, wet case]")
        dry, wet = pr
        if cases[dry].wet or not cases[wet].wet or cases[wet].dry_partner != dry:
            raise ConfigError(f"config.yaml: accuracy: pairs[{k}] = {pr!r}: the wet case's dry_partner "
                              "must be the dry case")
        pairs.append((dry, wet))
    if not pairs:
        raise ConfigError("config.yaml: accuracy: pairs: give at least one [dry case, wet case]")
    ladder = {}
    for key, values in _mapping(d.get("ladder", {}), "accuracy: ladder").items():
        if key not in PROFILE_KEYS:                 # seed too: another seed measures the noise floor
            raise ConfigError(f"config.yaml: accuracy: ladder: {key}: not a profile knob")
        if not isinstance(values, list) or not values:
            raise ConfigError(f"config.yaml: accuracy: ladder: {key} = {values!r}: must be a list of values")
        ladder[key] = tuple(values)        # each value is validated when its profile is built
    combos = []
    for k, combo in enumerate(d.get("combos") or []):
        if not isinstance(combo, dict) or len(combo) < 2:
            raise ConfigError(f"config.yaml: accuracy: combos[{k}] = {combo!r}: must map two or more "
                              "profile knobs to values")
        for key in combo:
            if key not in PROFILE_KEYS or key in ("seed",):
                raise ConfigError(f"config.yaml: accuracy: combos[{k}]: {key}: not a profile knob")
        combos.append(dict(combo))
    return Accuracy(base, tuple(pairs), ladder, tuple(combos))


def parse(raw: dict, fidelity: str | None = None) -> Config:
    raw = _mapping(raw, "top level")
    _no_unknown(raw, {"fidelity", "experiment", "liquids", "contact", "cases", "analysis", "guards",
                      "accuracy", "profiles"}, "top level")
    exp_d = _mapping(raw.get("experiment", {}), "experiment")
    _no_unknown(exp_d, {"drum_diameter_mm", "rpm"}, "experiment")
    experiment = Experiment(
        drum_radius=_num(exp_d, "drum_diameter_mm", "experiment", lo=1.0, lo_open=True) * MM / 2,
        omega=_num(exp_d, "rpm", "experiment", lo=0.0, lo_open=True) * 2 * math.pi / 60,
    )
    liquids = {}
    for lname, ld in _mapping(raw.get("liquids", {}), "liquids").items():
        sec = f"liquid {lname}"
        ld = _mapping(ld, sec)
        _no_unknown(ld, {"surface_tension_N_m", "viscosity_Pa_s"}, sec)
        liquids[lname] = Liquid(str(lname),
                                _num(ld, "surface_tension_N_m", sec, lo=0.0, hi=1.0, lo_open=True),
                                _num(ld, "viscosity_Pa_s", sec, lo=0.0, hi=1e3))
    cd = _mapping(raw.get("contact"), "contact")
    _no_unknown(cd, {"poisson", "restitution", "friction", "wall_friction"}, "contact")
    contact = Contact(
        poisson=_num(cd, "poisson", "contact", lo=0.0, hi=0.49),
        restitution=_num(cd, "restitution", "contact", lo=0.01, hi=1.0),
        friction=_num(cd, "friction", "contact", lo=0.0, hi=2.0),
        wall_friction=_num(cd, "wall_friction", "contact", lo=0.0, hi=2.0),
    )
    ad = _mapping(raw.get("analysis"), "analysis")
    _no_unknown(ad, {f.name for f in Analysis.__dataclass_fields__.values()}, "analysis")
    measure = _choice(ad, "verdict_measure", "analysis", IS_MEASURES, "IS_polar")
    analysis = Analysis(
        radial_bins=_num(ad, "radial_bins", "analysis", lo=2, hi=100, integer=True),
        sector_bins=_num(ad, "sector_bins", "analysis", lo=2, hi=360, integer=True),
        min_cell_particles=_num(ad, "min_cell_particles", "analysis", lo=1, hi=10000, integer=True),
        average_last_fraction=_num(ad, "average_last_fraction", "analysis", lo=0.0, hi=1.0, lo_open=True),
        verdict_measure=measure,
        verdict_sigma=_num(ad, "verdict_sigma", "analysis", lo=0.0, hi=10.0, lo_open=True),
    )
    gd = _mapping(raw.get("guards", {}), "guards")
    _no_unknown(gd, {f.name for f in Guards.__dataclass_fields__.values()}, "guards")
    guards = Guards(
        max_overlap_fraction=_num(gd, "max_overlap_fraction", "guards", lo=0.001, hi=0.5, default=0.25),
        energy_factor=_num(gd, "energy_factor", "guards", lo=0.01, hi=1e6, default=1.0),
        checks_per_revolution=_num(gd, "checks_per_revolution", "guards", lo=1, hi=100000, integer=True,
                                   default=200),
        checkpoints_per_revolution=_num(gd, "checkpoints_per_revolution", "guards", lo=0.0, hi=1000.0,
                                        default=2.0),
    )
    cases_raw = _mapping(raw.get("cases"), "cases")
    if not cases_raw:
        raise ConfigError("config.yaml: cases: no cases defined")
    cases = {str(n): _case(str(n), d, liquids) for n, d in cases_raw.items()}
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
    profiles = {str(n): _profile(str(n), d) for n, d in _mapping(raw.get("profiles"), "profiles").items()}
    fid = fidelity if fidelity is not None else raw.get("fidelity", "default")
    if fid not in profiles:
        raise ConfigError(f"config.yaml: fidelity = {fid!r}: no such profile (have: {', '.join(profiles)})")
    accuracy = _accuracy(raw.get("accuracy"), cases, profiles)
    cfg = Config(str(fid), experiment, contact, analysis, guards, cases, accuracy, profiles)
    first: dict[tuple, str] = {}
    for n, c in cases.items():
        cfg.sim_of[n] = first.setdefault(c.physics_key(), n)
    return cfg


class _Loader(yaml.SafeLoader):
    """YAML 1.2 floats: PyYAML's 1.1 rules read 2.0e5 (no exponent sign) as a string."""


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                 |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                 |\.[0-9_]+(?:[eE][-+][0-9]+)?
                 |[-+]?\.(?:inf|Inf|INF)
                 |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def load_raw(path: str | Path = "config.yaml") -> dict:
    try:
        return yaml.load(Path(path).read_text(), Loader=_Loader)
    except yaml.YAMLError as e:
        raise ConfigError(f"{path}: not valid YAML: {str(e).splitlines()[0]}") from None
    except OSError as e:
        raise ConfigError(f"{path}: cannot read: {e.strerror}") from None


def load(path: str | Path = "config.yaml", fidelity: str | None = None) -> Config:
    return parse(load_raw(path), fidelity)


def to_jsonable(obj) -> Any:
    return asdict(obj)
