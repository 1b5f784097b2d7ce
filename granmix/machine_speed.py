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
import platform
import statistics
import time
from pathlib import Path

from . import engines

FILE = "machine_speed.json"          # in the results tree (git-ignored; machine-local by nature)
PROBE_STEPS = 3000                   # timed steps, all in the turning drum
PROBE_REPEATS = 7
# us per atom-step of the probe on the calibration machines: the mean of the benchmark's two
# runs of this deck with granmix/contact 4 (docs/benchmarks/contact_kernel_k4.csv 0.178, median of
# 4; contact_kernel_contacts.csv 0.1817, median of 4; 2.56 touching pairs per atom in both)
REFERENCE_US = 0.180
REFERENCE_ROWS = ("contact_kernel_k4.csv", "contact_kernel_contacts.csv")
MIN_CPU_SHARE = 0.95                 # below: something ran beside the probe, its factor overstates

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
    the timed loop (the fastest repeat, and the median), the least CPU share any repeat had, and
    the factor over REFERENCE_US."""
    from .engines import lammps
    workdir = Path(workdir)
    repeats = repeats or PROBE_REPEATS
    s = probe_scene()
    info = lammps.write(s, workdir)
    n = info["n_particles"]
    us, shares = [], []
    for k in range(repeats):
        lammps.run(workdir / lammps.FRESH_DECK, workdir, label=f"probe {k + 1}/{repeats}")
        log = (workdir / lammps.LOG).read_text()
        loops = engines.loop_cpu(log)
        last = engines.last_loop_s(log)
        us.append(last / (n * PROBE_STEPS) * 1e6)
        if loops:
            shares.append(loops[1] / loops[0])
    # the fastest repeat: short repeats on a shared host are slowed by bursts of other work that
    # the reference's idle, interleaved median (spread 2.5 %) did not see
    best = min(us)
    return {"us_per_atom_step": round(best, 4), "us_median": round(statistics.median(us), 4),
            "us_all": [round(u, 4) for u in us], "reference_us": REFERENCE_US, "factor": round(best / REFERENCE_US, 3),
            "cpu_share_min": round(min(shares), 3) if shares else None,
            "n_particles": n, "steps": PROBE_STEPS, "repeats": repeats,
            "engine": f"lammps {lammps.version()}", "engine_build": lammps.build_id(vars(s)),
            "platform": platform.platform(), "cpu": _cpu_model(), "measured_at": time.time()}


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


def load(results: str | Path) -> tuple[float, str]:
    """(factor, what to say of it) for the results tree: this machine's measured factor when its
    probe is on record and was made on this platform, else 1 with the line saying why."""
    path = Path(results) / FILE
    if not path.is_file():
        return 1.0, (f"priced at the calibration machines' speed: `granmix probe` (about 30 s) measures "
                     f"this machine's")
    try:
        rec = json.loads(path.read_text())
        factor = float(rec["factor"])
        if not factor > 0:
            raise ValueError(factor)
    except (ValueError, KeyError, TypeError) as err:
        return 1.0, f"priced at the calibration machines' speed: {path} is damaged ({err}); run `granmix probe` again"
    if rec.get("platform") != platform.platform():
        return 1.0, (f"priced at the calibration machines' speed: {path} was measured on another platform "
                     f"({rec.get('platform')}); run `granmix probe` again")
    when = time.strftime("%Y-%m-%d", time.gmtime(rec.get("measured_at", 0)))
    return factor, (f"priced at this machine's speed: x{factor:.2f} the calibration machines' "
                    f"(`granmix probe` of {when}, {path})")


def describe(rec: dict) -> str:
    """The probe's result in one paragraph: what it measured, against what, and how far to trust it."""
    text = (f"probe: {rec['us_per_atom_step']:.3f} us per atom-step (the fastest of {rec['repeats']}: "
            f"{', '.join(f'{u:.3f}' for u in rec['us_all'])}; {rec['n_particles']} particles, {rec['steps']} "
            f"steps, granmix/contact, one core); the calibration machines: {rec['reference_us']:.3f}; this "
            f"machine: x{rec['factor']:.2f}")
    share = rec.get("cpu_share_min")
    if share is not None and share < MIN_CPU_SHARE:
        text += (f"\nWARNING: a repeat had {share:.0%} of its core (something else ran beside it): the factor "
                 f"overstates this machine's cost; probe again on an idle machine")
    return text
