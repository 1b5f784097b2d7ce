"""How fast this machine runs granmix's decks, against the machines granmix/cost.py was fit on.

cost.py's atom-step costs were measured on the calibration machines (the 2-core machines of the
kept runs, docs/results/*); the same decks run 1.4-1.5x slower on some machines of this class
(stop 25: docs/benchmarks/machine_speed*.md). `granmix probe` runs one fixed, short deck
here and writes results/machine_speed.json; `estimate` then prices every run at this machine's
speed.

The probe is the deck of the benchmark rows it is compared with (benchmarks/contact_kernel.py,
`dry granmix` of 4c/4i at N = 2000: 1,999 particles, 3,000 timed steps after 0.15 s of settling,
granmix/contact, the drum of 8 large diameters), built from the values below and never from the
user's config.yaml: editing a profile or a case does not change what the probe measures
(tests/test_machine_speed.py holds the two decks equal).
"""
from __future__ import annotations

import json
import math
import platform
import statistics
import time
from pathlib import Path

from . import engines

FILE = "machine_speed.json"          # in the results tree (git-ignored; machine-local by nature)
PROBE_STEPS = 3000                   # timed steps, all in the turning drum
PROBE_REPEATS = 7
# us per atom-step of the probe on the calibration machines, as the probe takes it (the fastest
# repeat): the mean of the fastest repeats of the benchmark's two runs of this deck with
# granmix/contact 4 (docs/benchmarks/contact_kernel_k4.csv 1.054 s, contact_kernel_contacts.csv
# 1.076 s, of 4 repeats each; their medians 0.178 and 0.182 us; 2.56 touching pairs per atom)
REFERENCE_US = 0.1776
REFERENCE_ROWS = ("contact_kernel_k4.csv", "contact_kernel_contacts.csv")
REFERENCE_KERNEL = "granmix/contact 4"   # the pair loop those rows ran: another one needs its own reference
MIN_CPU_SHARE = 0.95                 # below: something ran beside the probe, its factor overstates
# the probe's deck (comment lines left out) and packing (tests/test_machine_speed.py): the
# reference rows' deck and packing, plus the guard trace line added at stop 24 (one fix ave/time
# every guard check); a change to the deck, the packing or the plugin needs a new reference
PROBE_DECK_SHA256 = "d1290d17dc654011de77e40b4ad9f70defcde2219b822d796f1fe2eb724c072f"
PROBE_DATA_SHA256 = "2e9cc76e4b8076ca3e30e0e6df6e61f9e447ee8019ece27d82e3b38293740a31"

# the probe's own configuration: the values of config.yaml's `default` and 4c when the reference
# was measured (stops 21-22), with the benchmark's changes (a drum of 8 large diameters grown to
# 2,000 particles, 0.15 s settling, one seed)
PROBE_CASE = "4c"
PROBE_CONFIG = {
    "fidelity": "probe",
    "experiment": {"drum_diameter_mm": 140.0, "rpm": 7.5},
    "liquids": {"water": {"surface_tension_N_m": 0.072, "viscosity_Pa_s": 1.0e-3}},
    "contact": {"poisson": 0.25, "restitution": 0.6, "friction": 0.4, "wall_friction": 0.6},
    "cases": {PROBE_CASE: {"R1_mm": 0.75, "R2_mm": 1.0, "rho1_g_cm3": 2.5, "rho2_g_cm3": 2.5}},
    "analysis": {"radial_bins": 6, "sector_bins": 12, "min_cell_particles": 8, "cell_size_in_large_d": 3,
                 "floor_shuffles": 8, "min_window_frames": 8, "min_window_fraction": 0.25,
                 "verdict_measure": "IS_cells_corr", "verdict_sigma": 2.0},    # the schema's; not in the deck
    "guards": {"max_overlap_fraction": 0.25, "energy_factor": 1.0, "checks_per_revolution": 200,
               "checkpoints_per_revolution": 2},
    "profiles": {"probe": {
        "drum_diameter_in_large_d": 8, "min_particles": 2000, "affordable_particles": 0,
        "slab_depth_in_large_d": 2.2, "youngs_modulus_Pa": 1.0e6, "timestep_fraction": 0.25,
        "revolutions": 5.0, "froude": 0.01, "dumps_per_revolution": 20, "settle_s": 0.15,
        "packing_fraction": 0.55, "size_spread": 0.05, "cohesion_scale": 1.0, "capillary": "bridge",
        "contact_style": "granmix", "replicates": 1, "seed": 1}},
}


def probe_scene():
    """The probe's scene: PROBE_CONFIG's dry 4c bed, its turning run cut to PROBE_STEPS with one
    frame at each end (as the benchmark's)."""
    from . import config, scene
    cfg = config.parse(PROBE_CONFIG, "probe")
    s = scene.derive(cfg, PROBE_CASE)
    s.rotate_steps = PROBE_STEPS
    s.dump_every = PROBE_STEPS
    return s


def measure(workdir: str | Path, repeats: int | None = None) -> dict:
    """Run the probe `repeats` times in workdir (LAMMPS, one core): its cost per atom-step over
    the timed loop (the fastest repeat, and the median), the CPU share of the fastest repeat, and
    the factor over REFERENCE_US."""
    from .engines import lammps
    workdir = Path(workdir)
    repeats = repeats or PROBE_REPEATS
    s = probe_scene()
    kernel = lammps.kernel(vars(s))
    if kernel != REFERENCE_KERNEL:         # before the deck is written and the plugin built
        raise engines.EngineError(f"probe: the plugin's pair loop is {kernel}, its reference was measured with "
                                  f"{REFERENCE_KERNEL}: benchmark the new loop against it (README: This machine's speed)")
    n = lammps.write(s, workdir)["n_particles"]
    us, shares = [], []
    for k in range(repeats):
        lammps.run(workdir / lammps.FRESH_DECK, workdir, label=f"probe {k + 1}/{repeats}")
        log = (workdir / lammps.LOG).read_text()
        loops = engines.loop_cpu(log)
        last = engines.last_loop_s(log)
        us.append(last / (n * PROBE_STEPS) * 1e6)
        shares.append(loops[1] / loops[0] if loops else None)
    # the fastest repeat, on both sides: short repeats on a shared host are slowed by bursts of
    # other work (single repeats here 0.26-0.36 us) that the long runs average out
    best = min(range(repeats), key=us.__getitem__)
    return {"us_per_atom_step": round(us[best], 4), "us_median": round(statistics.median(us), 4),
            "us_all": [round(u, 4) for u in us], "reference_us": REFERENCE_US,
            "factor": round(us[best] / REFERENCE_US, 3),
            "cpu_share": None if shares[best] is None else round(shares[best], 3),
            "n_particles": n, "steps": PROBE_STEPS, "repeats": repeats, "kernel": kernel,
            "engine": f"lammps {lammps.version()}", "engine_build": lammps.build_id(vars(s)),
            "platform": platform.platform(), "cpu": _cpu_model(), "measured_at": time.time()}


def factor_of(rec: dict) -> float:
    """A record's factor against today's reference: its fastest repeat over REFERENCE_US (also for
    a record made when the probe took the median, or before the reference was revised);
    ValueError when it holds none."""
    us = min(float(u) for u in rec["us_all"])
    if not (math.isfinite(us) and us > 0):
        raise ValueError(f"fastest repeat {us} us")
    return us / REFERENCE_US


def deck_digests(workdir: str | Path) -> tuple[str, str]:
    """sha256 of a written probe's deck (comment lines left out: they name paths and versions)
    and of its initial packing, to hold against PROBE_DECK_SHA256 / PROBE_DATA_SHA256."""
    import hashlib
    from .engines import lammps
    workdir = Path(workdir)
    deck = "\n".join(line for line in (workdir / lammps.FRESH_DECK).read_text().splitlines()
                     if not line.startswith("#"))
    return (hashlib.sha256(deck.encode()).hexdigest(),
            hashlib.sha256((workdir / "data.init").read_bytes()).hexdigest())


def _cpu_model() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def save(record: dict, results: str | Path) -> Path:
    path = Path(results) / FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=1) + "\n")
    return path


CALIBRATION = "priced at the calibration machines' speed"


def load(results: str | Path) -> tuple[float, str]:
    """(cost factor, what to say of it) for the results tree: this machine's measured factor when
    its probe is on record and was made here (the same platform and processor, the same pair
    loop), else 1 with the line saying why."""
    path = Path(results) / FILE
    if not path.is_file():
        return 1.0, f"{CALIBRATION}: `granmix probe` (about 30 s) measures this machine's"
    try:
        rec = json.loads(path.read_text())
        factor = factor_of(rec)
        when = time.strftime("%Y-%m-%d", time.gmtime(float(rec["measured_at"])))
    except (ValueError, KeyError, TypeError, OverflowError, OSError) as err:
        return 1.0, f"{CALIBRATION}: {path} is damaged ({err}); run `granmix probe` again"
    here = {"platform": platform.platform(), "cpu": _cpu_model(), "kernel": REFERENCE_KERNEL}
    for key, value in here.items():
        if rec.get(key) != value:
            return 1.0, (f"{CALIBRATION}: {path} was measured with another {key} ({rec.get(key)}, here {value}); "
                         f"run `granmix probe` again")
    line = f"priced at this machine's speed: x{factor:.2f} the calibration machines' (`granmix probe` of {when}, {path})"
    share = rec.get("cpu_share")
    if isinstance(share, (int, float)) and share < MIN_CPU_SHARE:
        line += f"; its timed repeat had {share:.0%} of its core: the factor overstates, probe again on an idle machine"
    return factor, line


def describe(rec: dict) -> str:
    """The probe's result in one paragraph: what it measured, against what, and how far to trust it."""
    text = (f"probe: {rec['us_per_atom_step']:.3f} us per atom-step (the fastest of {rec['repeats']}: "
            f"{', '.join(f'{u:.3f}' for u in rec['us_all'])}; {rec['n_particles']} particles, {rec['steps']} "
            f"steps, granmix/contact, one core); the calibration machines: {REFERENCE_US:.4f}; this "
            f"machine: x{factor_of(rec):.2f}")
    share = rec.get("cpu_share")
    if share is not None and share < MIN_CPU_SHARE:
        text += (f"\nWARNING: the fastest repeat had {share:.0%} of its core (something else ran beside it): the "
                 f"factor overstates this machine's cost; probe again on an idle machine")
    return text
