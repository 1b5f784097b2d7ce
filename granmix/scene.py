"""Derive the Scene of one simulation from a Case, the profile and shared settings.

The Scene holds every number a deck needs and every decision (timestep and the
limit that set it, rotation rate, which effects are on). Templates only read it.
"""
from __future__ import annotations

import hashlib
from pathlib import Path
import json
import math
from dataclasses import dataclass, asdict, field

from . import contact, engines, stiffness, timestep
from .capillary import BridgeLaw
from .phase import classify_case
from .config import (Case, Config, ConfigError, expected_count, max_bridges_per_particle, scene_size, split_run,
                     unaffordable)

G = 9.81

# the scene fields of the stopping rule (pipeline.lengthen): in neither digest nor lineage
LENGTHENING = ("cap_rotate_steps", "step_rotate_steps")

# the code files a digest hashes, as this process first read them. The workflow's jobs are
# threads of one Snakemake process (profiles/default): the Python it imported at start packs and
# writes every deck, so a source edited while it runs must not be hashed as if it had
_CODE_AS_IMPORTED: dict[Path, bytes] = {}


def _input_bytes(path: Path) -> bytes:
    """The bytes of one digest input; a Python source changed since this process first hashed
    it is refused, with what to do (templates are read when rendered: hashed as they are)."""
    data = Path(path).read_bytes()
    if Path(path).suffix != ".py":
        return data
    first = _CODE_AS_IMPORTED.setdefault(Path(path), data)
    if first != data:
        raise ConfigError(f"{path}: changed while this workflow runs (its decks are written by the code it "
                          "started with): let it finish or stop it, then run snakemake again")
    return data


@dataclass(frozen=True)
class PairBridge:
    i: int
    j: int
    law: BridgeLaw


@dataclass
class Scene:
    sim: str
    profile: str
    radius: tuple[float, float]          # nominal radius per type (m)
    density: tuple[float, float]
    size_spread: float
    drum_radius: float
    slab_depth: float
    packing_fraction: float
    youngs_modulus: float
    poisson: float
    restitution: float
    friction: float
    wall_friction: float
    timestep: float
    timestep_limit: str                   # the limit that set the timestep, and why
    timestep_limits: dict                 # every limit considered: name -> dt (s)
    rayleigh_time: float
    omega: float
    froude: float
    revolutions: float
    settle_steps: int
    rotate_steps: int
    dump_every: int
    thermo_every: int
    skin: float
    seed: int
    capillary: str | None                 # None when dry
    gamma: float | None                   # effective surface tension (scaled)
    cohesion_scale: float
    bridges: list[PairBridge] = field(default_factory=list)
    table_points: int = 2000
    viscosity: float = 0.0               # Pa s; > 0 only when the bridge model adds the viscous force
    viscous_min_gap: float = 0.0         # m, regularisation of 6 pi mu R*^2 v_n / S
    max_bridges: int = 0                 # partner slots per atom for the bridge model
    contact_slots: int = 0               # contact_style granmix: slots per atom for contacts and bridges
    bridge_volume_radius: float = 0.0    # m: every bridge holds 0.1 % of this sphere; 0 = of its pair's larger
    wetting_rule: str = "min"            # cos(theta) of an unlike pair (scene.wetting_cosine)
    unresolved: str = ""                 # why the scene is below the resolution floor ("" = resolved)
    # guards (granmix/config.py Guards) and checkpoints
    guard_every: int = 0                 # steps between in-deck guard checks
    ke_limit: float = 0.0                # J: energy_factor x M g D
    max_overlap_fraction: float = 0.25
    overlap_guard_types: tuple = (1, 2)
    radius_min: tuple = (0.0, 0.0)       # smallest radius per type (m), spread included
    checkpoint_every: int = 0            # steps between restart files while the drum turns; 0 = none
    contact_style: str = "granmix"       # or "granular", "hertz_history" (granmix/contact.py)
    engine: str = engines.DEFAULT        # granmix.engines: the DEM code that runs this scene
    mpi_ranks: int = 1                   # >1: comm_style tiled, RCB rebalanced at every dump
    hertz_history: dict = field(default_factory=dict)   # its Kn, Kt, gamma_n, gamma_t
    youngs_modulus_why: str = ""         # why E is above the profile's (youngs_modulus_rule bed_load), "" if not
    # lengthening toward a plateau (config.Profile): 0 = a fixed length; whole frames, like rotate_steps
    cap_rotate_steps: int = 0            # the longest a run of this scene gets
    step_rotate_steps: int = 0           # how much longer each lengthening makes it

    @property
    def wet(self) -> bool:
        return self.capillary is not None

    @property
    def period(self) -> float:
        return 2.0 * math.pi / self.omega

    @property
    def settle_time(self) -> float:
        return self.settle_steps * self.timestep

    @property
    def total_steps(self) -> int:
        return self.settle_steps + self.rotate_steps

    def as_dict(self) -> dict:
        d = asdict(self)
        d["wet"] = self.wet
        d["period_s"] = self.period
        for b, pb in zip(d["bridges"], self.bridges):
            b["law"].update(R_eff=pb.law.R_eff, volume=pb.law.volume,
                            rupture_distance=pb.law.rupture_distance,
                            contact_force=pb.law.contact_force)
        return d

    def digest(self) -> str:
        """Changes whenever anything that reaches the engine changes: the scene, the deck
        template, the code that packs the initial state and, for bridge decks, the plugin.
        The lengthening cap and step never reach the engine: a change of them is simulate's
        (its `stopping` trigger, pipeline.stopping_digest), not a new deck."""
        return self._hash(LENGTHENING)

    def lineage(self) -> str:
        """The digest without the run length and the profile's name: two scenes of one lineage
        are the same physics from the same start, one run longer; the longer continues the
        shorter's final state (also when another profile asks for it, e.g. a study's base)."""
        return self._hash(("revolutions", "rotate_steps", "profile", *LENGTHENING))

    @property
    def lengthens(self) -> bool:
        """A run of this scene is lengthened toward its plateau (README: Run length)."""
        return self.cap_rotate_steps > self.rotate_steps

    def longer_rotate_steps(self) -> int | None:
        """The next length of a run without a plateau (README: Run length), None at the cap."""
        if not self.lengthens:
            return None
        return min(self.rotate_steps + self.step_rotate_steps, self.cap_rotate_steps)

    def _hash(self, leave_out: tuple[str, ...]) -> str:
        physics = self.as_dict()
        physics.pop("unresolved")              # a judgement of the analysis, not an engine input
        physics.pop("youngs_modulus_why")      # words; the modulus itself is hashed
        for key in leave_out:
            physics.pop(key)
        h = hashlib.sha256(json.dumps(physics, sort_keys=True).encode())
        eng = engines.get(self.engine)
        for f in eng.inputs(self):
            h.update(f.name.encode() + _input_bytes(f))
        h.update(eng.version().encode())       # another engine build: another trajectory
        return h.hexdigest()[:16]




def wetting_cosine(theta_i: float, theta_j: float, rule: str) -> float:
    """cos(theta) of the bridge between surfaces of two wetting angles. "min": the smaller
    cosine, the classifier's rule (the less wettable surface governs the bond number);
    "mean": both surfaces count, (cos_i + cos_j) / 2, the first-order form of the
    asymmetric bridge (Willett et al. 2000). Using the classifier's own rule inside the DEM
    builds part of the prediction into the test: "mean" is its sensitivity check."""
    ci, cj = math.cos(theta_i), math.cos(theta_j)
    return min(ci, cj) if rule == "min" else 0.5 * (ci + cj)


def _check_overlaps(cfg: Config, sim: str, smallest, speed: float, bridges, youngs: float,
                    simulated: bool) -> None:
    """Refuse, before anything runs, a scene whose own physics would break the overlap guard:
    collisions at the scene's impact speed, a bridge pulling two particles into contact, or
    (a scene that is simulated) the bed's own load on its smallest particles."""
    prof, con, bound = cfg.profile, cfg.contact, cfg.guards.max_overlap_fraction
    where = (f"config.yaml: case {sim}: profile {prof.name}: youngs_modulus_Pa = {prof.youngs_modulus:g}"
             + (f" (raised to {youngs:g} by youngs_modulus_rule {prof.youngs_modulus_rule})"
                if youngs != prof.youngs_modulus else ""))
    if simulated:
        expect = stiffness.TAIL_TYPICAL * load_overlap(cfg, cfg.cases[sim], youngs)
        if expect > bound:
            need = stiffness.modulus_for(expect, youngs, bound)
            # what bed_load would give: the E of every case with these particles (the worst of them)
            design, _ = youngs_modulus(cfg.with_profile(youngs_modulus_rule="bed_load"), cfg.cases[sim])
            raise ConfigError(f"{where}: the bed's load on its smallest particles is expected to overlap them "
                              f"{expect:.0%} of their radius > guards.max_overlap_fraction {bound:g} (granmix/"
                              f"stiffness.py; README: Bed load); set youngs_modulus_rule: bed_load ("
                              f"{design:.2g} Pa for these particles, with the margin of the largest tail measured), "
                              f"or raise youngs_modulus_Pa to at least {need:.2g} (for every case of the profile)")
    rho = {t: d for t, _, d in smallest}
    rad = {t: r for t, r, _ in smallest}
    mass = {t: rho[t] * 4 / 3 * math.pi * rad[t] ** 3 for t in rad}
    for a in rad:
        for b in rad:
            if a > b:
                continue
            d = timestep.hertz_max_overlap(rad[a], mass[a], rad[b], mass[b], youngs,
                                           con.poisson, speed) / min(rad[a], rad[b])
            if d > bound:
                raise ConfigError(f"{where}: collisions of types {a}-{b} at {speed:.2g} m/s overlap "
                                  f"{d:.0%} of the smaller radius > guards.max_overlap_fraction {bound:g}")
    for b in bridges:
        r_i, r_j = rad[b.i], rad[b.j]
        d = timestep.hertz_static_overlap(r_i, r_j, youngs, con.poisson,
                                          b.law.contact_force) / min(r_i, r_j)
        if d > 0.5 * bound:
            raise ConfigError(f"{where}: the bridge of types {b.i}-{b.j} alone pulls them {d:.0%} of the "
                              f"smaller radius into overlap (> half of guards.max_overlap_fraction {bound:g}); "
                              "stiffen the particles or lower cohesion_scale")


def load_overlap(cfg: Config, case: Case, youngs: float) -> float:
    """stiffness.load_overlap of the case's scene at modulus `youngs`; wet, with the pulls on
    the load's path: the large particle's bridge to the small one it rests on, and that one's
    bridge to the small one below (of a like pair, both are its one bridge law)."""
    prof = cfg.profile
    drum_radius, _ = scene_size(case, prof)
    pull = 0.0
    if case.wet:
        gamma = case.liquid.surface_tension * cohesion_factor(cfg, case, drum_radius)
        small, large = sorted((1, 2), key=lambda t: case.particles[t - 1].radius)
        law = {(b.i, b.j): b.law.contact_force for b in pair_bridges(cfg, case, gamma)}
        pull = law[tuple(sorted((small, large)))] + law[(small, small)]
    return stiffness.load_overlap(tuple(p.radius * (1 - prof.size_spread) for p in case.particles),
                                  max(p.radius for p in case.particles), tuple(p.density for p in case.particles),
                                  prof.packing_fraction, drum_radius, youngs, cfg.contact.poisson, pull)


def youngs_modulus(cfg: Config, case: Case) -> tuple[float, str]:
    """The case's E and, when the profile's rule raised it, why. youngs_modulus_rule bed_load:
    the softest E at or above the profile's at which TAIL_ENVELOPE x the load overlap of every
    case with the same particles stays at the guard; one E for all of them, so that a wet case
    and its dry partner differ by the liquid alone."""
    prof = cfg.profile
    if prof.youngs_modulus_rule == "fixed":
        return prof.youngs_modulus, ""
    def sizes(c: Case) -> tuple:
        return tuple(sorted((p.radius, p.density) for p in c.particles))    # either order in config.yaml
    same = [c for c in cfg.cases.values() if sizes(c) == sizes(case)]
    worst_x, worst = max((load_overlap(cfg, c, prof.youngs_modulus), c.name) for c in same)
    bound = cfg.guards.max_overlap_fraction
    e = stiffness.modulus_for(stiffness.TAIL_ENVELOPE * worst_x, prof.youngs_modulus, bound)
    if e == prof.youngs_modulus:
        return e, ""
    return e, (f"bed_load: at {prof.youngs_modulus:g} Pa case {worst}'s bed load overlaps its smallest particles "
               f"{worst_x:.3g} of their radius, x {stiffness.TAIL_ENVELOPE:g} (the largest measured tail) "
               f"> guards.max_overlap_fraction {bound:g}")


def _skin(r_small: float, bridges, spread: float) -> float:
    """Half the smallest radius. The bridge style shares the contact style's neighbour list
    (one build, fewer pairs) when the skin covers the longest rupture distance: a bridge deck
    stretches its skin up to 1.5x for that; beyond, the style keeps a list of its own."""
    skin = 0.5 * r_small
    need = max((1.02 * b.law.rupture_distance * (1 + spread) for b in bridges), default=0.0)
    return need if skin < need <= 1.5 * skin else skin


def large_particles(drum_radius: float, case: Case, slab: float, packing: float, spread: float) -> float:
    """Particles of the larger component in the half-filled drum (equal solid volumes)."""
    r_large = max(p.radius for p in case.particles)
    per_component = 0.5 * packing * 0.5 * math.pi * drum_radius ** 2 * slab
    return per_component / (4 / 3 * math.pi * r_large ** 3 * (1 + spread ** 2))


def resolution(cfg: Config, case: Case, drum_radius: float, slab: float) -> str:
    """Why a scene is too small to mean anything ("" when it is not): a drum narrower than
    analysis.resolution_min_drum_in_large_d large diameters, or fewer large particles than
    resolution_min_large_particles (the outer annulus of a 12-diameter drum is barely one
    large particle wide: a perfectly mixed bed reads IS_radial 0.2 there); or, at the floor, more
    particles than the profile's affordable_particles (it cannot afford the case, and a smaller
    scene would measure nothing)."""
    a, prof = cfg.analysis, cfg.profile
    r_large = max(p.radius for p in case.particles)
    d_large = drum_radius / r_large
    n_large = large_particles(drum_radius, case, slab, prof.packing_fraction, prof.size_spread)
    why = []
    if d_large < a.resolution_min_drum_in_large_d:
        why.append(f"drum {d_large:.0f} large diameters < {a.resolution_min_drum_in_large_d:g}")
    if n_large < a.resolution_min_large_particles:
        why.append(f"about {n_large:.0f} large particles < {a.resolution_min_large_particles}")
    if not why and unaffordable(case, prof):
        n = expected_count(drum_radius, case, slab, prof.packing_fraction, prof.size_spread)
        why.append(f"about {n:.0f} particles > affordable_particles {prof.affordable_particles} of this profile")
    return "; ".join(why)


def not_simulated(cfg: Config, s: Scene) -> bool:
    """A scene recorded `unresolved` and never built: below the floor (unless the profile runs
    such scenes as plumbing, run_unresolved), or beyond what the profile affords (always)."""
    return _not_built(cfg, cfg.cases[s.sim], s.unresolved)


def _not_built(cfg: Config, case: Case, unresolved: str) -> bool:
    return bool(unresolved) and (not cfg.profile.run_unresolved or unaffordable(case, cfg.profile))


def resolving_drum_in_large_d(cfg: Config, case: Case) -> float:
    """The smallest drum (in large diameters) that meets the resolution floor."""
    prof, a = cfg.profile, cfg.analysis
    r_large = max(p.radius for p in case.particles)
    slab = prof.slab_depth_in_large_d * 2.0 * r_large
    per_r2 = large_particles(1.0, case, slab, prof.packing_fraction, prof.size_spread)
    return max(a.resolution_min_drum_in_large_d, math.sqrt(a.resolution_min_large_particles / per_r2) / r_large)


def rotation_rate(cfg: Config, drum_radius: float) -> float:
    """omega (rad/s): the profile's rpm, else its Froude number (else the experiment's) kept in
    the smaller drum, Fr = omega^2 R / g (the rolling regime scales with Fr)."""
    prof = cfg.profile
    if prof.rpm is not None:
        return prof.rpm * 2 * math.pi / 60
    fr = prof.froude if prof.froude is not None else cfg.experiment.froude
    return math.sqrt(fr * G / drum_radius)


def cohesion_factor(cfg: Config, case: Case, drum_radius: float) -> float:
    """Surface tension x this. The drum rule weakens cohesion in a drum smaller than the
    experiment's as D_sim / D_exp, keeping Bo_g x d / D (capillary stress over the bed's
    hydrostatic stress) at its value; cohesion_scale multiplies either. The bond rule lowers
    it (never raises it) until the case's largest Bond number, Bo_11, Bo_22 or Bo_12 of the
    classifier, is bond_number_cap: a uniform factor leaves Re1 and Re2, hence the predicted
    phase, unchanged, and gives every case the same strongest bond relative to weight."""
    prof = cfg.profile
    factor = prof.cohesion_scale
    if prof.cohesion_rule == "drum":
        factor *= drum_radius / cfg.experiment.drum_radius
    elif prof.cohesion_rule == "bond" and case.wet:
        c = classify_case(case)               # wetting angles below 90 degrees: every Bo_g > 0
        factor = min(factor, prof.bond_number_cap / max(c.Bo11, c.Bo22, c.Bo12))
    return factor


def pair_bridges(cfg: Config, case: Case, gamma: float) -> list[PairBridge]:
    """The bridge law of each type pair: its wetting cosine (the profile's rule for unlike
    pairs) and its volume (0.1 % of the largest particle, or of the pair's larger)."""
    prof = cfg.profile
    r_large = max(p.radius for p in case.particles)
    out = []
    for i, j in ((1, 1), (1, 2), (2, 2)):
        pi_, pj = case.particles[i - 1], case.particles[j - 1]
        cos_ij = wetting_cosine(pi_.contact_angle, pj.contact_angle, prof.wetting_rule)
        out.append(PairBridge(i, j, BridgeLaw(pi_.radius, pj.radius, gamma, cos_ij,
                                              r_large if prof.bridge_volume == "system" else None)))
    return out


def step_counts(cfg: Config, dt: float, period: float) -> dict:
    """Steps of the run at timestep dt: frames every 1/dumps_per_revolution, settling and
    rotation as whole numbers of frames (so frames fall on the start and the end), thermo
    output 100 times a revolution."""
    prof = cfg.profile
    steps_per_rev = period / dt
    dump_every = max(1, round(steps_per_rev / prof.dumps_per_revolution))
    return {"dump_every": dump_every,
            "settle_steps": math.ceil(prof.settle_s / dt / dump_every) * dump_every,
            "rotate_steps": math.ceil(prof.revolutions * steps_per_rev / dump_every) * dump_every,
            "cap_rotate_steps": math.ceil(prof.revolutions_cap * steps_per_rev / dump_every) * dump_every,
            "step_rotate_steps": math.ceil(prof.revolutions_step * steps_per_rev / dump_every) * dump_every,
            "thermo_every": max(1, round(steps_per_rev / 100))}


def derive(cfg: Config, run: str, rotate_steps: int | None = None) -> Scene:
    """The scene of one run: a simulation, or replicate k of it ('4c+r2': seed + k - 1);
    rotate_steps: a run lengthened toward its plateau (pipeline.simulate), else the profile's."""
    sim, replicate = split_run(run)
    case: Case = cfg.cases[sim]
    prof = cfg.profile
    con = cfg.contact
    p1, p2 = case.particles
    r_large = max(p1.radius, p2.radius)
    drum_radius, slab = scene_size(case, prof)

    omega = rotation_rate(cfg, drum_radius)
    froude = omega ** 2 * drum_radius / G
    period = 2 * math.pi / omega
    cohesion = cohesion_factor(cfg, case, drum_radius)
    gamma = case.liquid.surface_tension * cohesion if case.wet else None
    bridges = pair_bridges(cfg, case, gamma) if case.wet else []

    r_small = min(p1.radius, p2.radius) * (1 - prof.size_spread)
    model = case.capillary_model(prof)
    bridge = model == "bridge"
    viscosity = case.liquid.viscosity if bridge and prof.bridge_viscosity else 0.0
    viscous_min_gap = 0.01 * r_small if viscosity > 0 else 0.0

    # timestep: the smallest of every stiff time scale present (granmix/timestep.py)
    smallest = [(k + 1, p.radius * (1 - prof.size_spread), p.density) for k, p in enumerate(case.particles)]
    speed = timestep.collision_speed(r_large, omega, drum_radius)
    youngs, youngs_why = youngs_modulus(cfg, case)
    unresolved = resolution(cfg, case, drum_radius, slab)
    simulated = not _not_built(cfg, case, unresolved)
    lims = timestep.limits(smallest, youngs, con.poisson, prof.timestep_fraction,
                           prof.steps_per_collision, speed,
                           [(b.i, b.j, b.law) for b in bridges], viscosity, viscous_min_gap)
    chosen = timestep.choose(lims)
    dt = chosen.dt
    _check_overlaps(cfg, sim, smallest, speed, bridges, youngs, simulated)

    gd = cfg.guards
    per_component = 0.5 * prof.packing_fraction * 0.5 * math.pi * drum_radius ** 2 * slab
    bed_mass = sum(per_component * p.density for p in case.particles)

    steps_per_rev = period / dt
    counts = step_counts(cfg, dt, period)
    dump_every, settle, rotate = counts["dump_every"], counts["settle_steps"], counts["rotate_steps"]
    frames = max(rotate, counts["cap_rotate_steps"]) // dump_every + 1
    if frames < cfg.analysis.min_window_frames and not prof.plumbing_only:
        raise ConfigError(f"config.yaml: profile {prof.name}: dumps_per_revolution = {prof.dumps_per_revolution}: "
                          f"case {sim}'s runs have {frames} frames, fewer than analysis.min_window_frames "
                          f"{cfg.analysis.min_window_frames}: none could pass the plateau test, so no case would "
                          "get a verdict (more frames per revolution, or more revolutions)")
    if rotate_steps is not None:
        if rotate_steps % dump_every or not rotate <= rotate_steps <= max(rotate, counts["cap_rotate_steps"]):
            raise ValueError(f"{run}: {rotate_steps} rotating steps: not whole frames of {dump_every} "
                             f"between {rotate} and the cap {counts['cap_rotate_steps']}")
        rotate = rotate_steps
    t_r = next(lim.dt for lim in lims if lim.name == "rayleigh") / prof.timestep_fraction

    scene = Scene(
        sim=sim, profile=prof.name, engine=case.engine or prof.engine,
        radius=(p1.radius, p2.radius), density=(p1.density, p2.density),
        size_spread=prof.size_spread, drum_radius=drum_radius, slab_depth=slab,
        packing_fraction=prof.packing_fraction, youngs_modulus=youngs, youngs_modulus_why=youngs_why,
        poisson=con.poisson, restitution=con.restitution, friction=con.friction,
        wall_friction=con.wall_friction, timestep=dt, timestep_limit=f"{chosen.name}: {chosen.why}",
        timestep_limits={lim.name: lim.dt for lim in lims}, rayleigh_time=t_r,
        omega=omega, froude=froude, revolutions=rotate * dt / period,
        settle_steps=settle, rotate_steps=rotate, dump_every=dump_every,
        cap_rotate_steps=max(rotate, counts["cap_rotate_steps"]), step_rotate_steps=counts["step_rotate_steps"],
        thermo_every=counts["thermo_every"], skin=_skin(r_small, bridges if bridge else [], prof.size_spread), seed=prof.seed + replicate - 1,
        capillary=model, gamma=gamma,
        cohesion_scale=cohesion if case.wet else 1.0, bridges=bridges,
        viscosity=viscosity, viscous_min_gap=viscous_min_gap,
        bridge_volume_radius=r_large if case.wet and prof.bridge_volume == "system" else 0.0,
        # the rule only matters for unlike angles: a pair of equal ones is one scene under both
        wetting_rule=(prof.wetting_rule if case.wet and p1.contact_angle != p2.contact_angle else "min"),
        unresolved=unresolved,
        max_bridges=max_bridges_per_particle((p1.radius, p2.radius), prof.size_spread) if bridge else 0,
        contact_slots=(max_bridges_per_particle((p1.radius, p2.radius), prof.size_spread)
                       if prof.contact_style == "granmix" else 0),
        guard_every=max(1, round(steps_per_rev / gd.checks_per_revolution)),
        ke_limit=gd.energy_factor * bed_mass * G * 2.0 * drum_radius,
        max_overlap_fraction=gd.max_overlap_fraction,
        radius_min=tuple(r for _, r, _ in smallest),
        contact_style=prof.contact_style,
        mpi_ranks=prof.mpi_ranks,
        hertz_history=(contact.hertz_history_constants(
            youngs, con.poisson, con.restitution, *min(smallest, key=lambda t: t[1])[1:], speed)
            if prof.contact_style == "hertz_history" else {}),
        checkpoint_every=(max(dump_every, round(steps_per_rev / gd.checkpoints_per_revolution / dump_every)
                              * dump_every) if gd.checkpoints_per_revolution > 0 else 0),
    )
    # what the engine cannot run, named by the knob to change (the engine's folder knows)
    refused = engines.get(scene.engine).unsupported(scene)
    if refused:
        key, why = refused
        where = "engine" if key == "engine" and case.engine else f"profile {prof.name}: {key}"
        raise ConfigError(f"config.yaml: case {sim}: {where} = {getattr(scene, key)!r}: {why}")
    return scene
