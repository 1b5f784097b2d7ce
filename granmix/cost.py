"""What a simulation costs in engine core-seconds: `estimate` and the DAG's longest-first order
read it here (and a cluster profile's resource requests should, #14).

core-seconds = N x (settle + rotate steps) x the cost of one atom-step of its contact style,
dry or wet, x the factor of its mixture. The costs are those of granmix's own decks inside
`snakemake -j2` on this 2-core machine class: both cores busy, guards, dumps and checkpoints
included. `benchmarks/estimate_calibration.py` fits them from every kept run of the workflow
(docs/results/*): an atom-step's cost is the run's wall_s / (steps x N) times the CPU share the
run had of its core (LAMMPS's own "% CPU use" of its loops: run.json `cpu_fraction`, or for
older runs the tree's cpu_use.csv read from their logs, benchmarks/cpu_use.py), because a run
beside a third busy process takes longer than it costs; where no share is known (every pair
granular run, a few others), its wall time. Medians both: a mixture's factor is the
median of its runs' cost over their group's median (style, wet, drum wall, pair-loop
generation), learned across every style, since what a mixture costs (its contacts per atom:
3.1-3.9 neighbours per atom for 1:1 and 1.1:1, 5.2-5.5 for 1.3:1 and 1.9:1) is a matter of its
packing, not of the kernel; a style's cost is the median of cost / factor over the runs of
today's decks (pair granular on the region wall, granmix/contact's pair loop PRICED_KERNEL on
fix granmix/drum; a newer loop is priced from it by KERNEL_RATIO). The script writes every run's
measured and estimated time to docs/benchmarks/estimate_calibration.{csv,md}; tests/test_cost.py
checks these numbers against that table.
How well it predicts, out of sample (`--holdout TREE ...`: factors and costs learned without
those trees; stop 22): long_bond_k4 (52 runs, kernel 3): on CPU time 47 of the 47 runs whose
share is known within 20 % (0.87-1.15); on wall time 33 of 52 (0.88-1.90), the misses being runs
that had 65-87 % of a core (stop 20's tests and CI beside them) or whose share is not known;
kernel4 (18 runs of generation 4, priced from generation 3 by KERNEL_RATIO): on CPU time 17 of
17 (0.83-1.07), on wall time 18 of 18 (0.84-1.09). Earlier, on wall time: stop 13's `all` 26 of 26
(0.81-1.19), stop 16's 21 of 26 (0.70-0.98), stop 18's kernel-3 runs 18 of 18 (0.88-1.17).
Caveats: a mixture no kept run has simulated costs its style's median (factor 1; the four
mixtures above span 0.73-1.15), and the largest kept scene holds 3,093 particles, so the
26,500-particle 4:1 scenes of `overnight` are an extrapolation.
`hertz_history` (dry only, never run by the workflow's kept results) is pair granular's cost
times the ratio of the two in docs/benchmarks/contact_kernel.md (0.228 / 0.393 at N = 2000)."""
from __future__ import annotations

from . import engines
from .config import expected_count_of_radii

# (cost style, wet) -> us per atom-step (medians, see the module docstring); the cost style is
# the contact style for LAMMPS and the engine for LIGGGHTS (engines.<name>.cost_style)
US_PER_ATOM_STEP = {
    ("granular", False): 0.493,     # 16 runs (wall/gran/region)
    ("granular", True): 0.623,      # 40 runs
    ("granmix", False): 0.196,      # 28 runs (fix granmix/drum, PRICED_KERNEL: kernel3, cohesion_bond, long_bond_k4)
    ("granmix", True): 0.219,       # 78 runs
    ("liggghts", False): 0.543,     # 4 runs (the engines study, stop 14: mesh drum)
    ("liggghts", True): 0.931,      # 4 runs (easo/capillary/viscous)
}
# mixture (radii in mm, smaller first) -> its cost per atom-step over its style's median, from
# every kept run of the mixture (306 runs, any style, engine, wall and pair-loop generation)
MIXTURE_FACTOR: dict[tuple[float, float], float] = {
    (0.4, 0.4): 0.728,              # 3a, 3b: 50 runs
    (0.4, 0.75): 1.145,             # 4b, 4e, 4h, 4k: 56 runs
    (0.75, 1.0): 1.129,             # 4c, 4f, 4i, 4l (7a, 7b): 110 runs
    (0.9, 1.0): 0.786,              # 5a, 5b, 7d (7c): 90 runs
}
US_PER_ATOM_STEP[("hertz_history", False)] = round(US_PER_ATOM_STEP[("granular", False)] * 0.228 / 0.393, 3)
# granmix/contact's costs above are fit from the kept runs of one pair-loop generation (run.json
# `kernel`); a newer generation is priced as those times its cost over that one, dry and wet,
# measured side by side in one benchmark run (benchmarks/contact_kernel.py --earlier <a commit of
# PRICED_KERNEL>), until runs of its own are kept and the costs refit from them
PRICED_KERNEL = "granmix/contact 3"
KERNEL_RATIO: dict[str, dict[bool, float]] = {
    # stop 21, docs/benchmarks/contact_kernel_k4.md (4 interleaved repeats against 93d0dd1's
    # generation 3, idle machine): medians over 4c/4i and 4a/4d at N = 2000 and 8000 (dry 0.93-1.00,
    # the same frames; wet 0.92-1.03)
    "granmix/contact 4": {False: 0.985, True: 0.968},
}


def expected_particles(scene) -> float:
    """The count the packing aims at (config.expected_count) from the scene's own fields."""
    return expected_count_of_radii(scene.drum_radius, scene.radius, scene.slab_depth, scene.packing_fraction,
                                   scene.size_spread)


def mixture_key(radii) -> tuple[float, float]:
    """A mixture as the cost table names it: its two radii in mm (smaller first), 3 decimals."""
    small, large = sorted(float(r) for r in radii)
    return round(small * 1e3, 3), round(large * 1e3, 3)


def mixture_factor(radii) -> float:
    """Cost per atom-step of this mixture relative to its contact style's median; 1 for a mixture
    no kept run has simulated (its estimate then carries the whole spread, README: Estimate)."""
    return MIXTURE_FACTOR.get(mixture_key(radii), 1.0)


def unpriced_note(radii) -> str:
    """What `estimate` says of a mixture no kept run has simulated: it is priced at factor 1,
    and how far the kept mixtures' factors range (the nearest by size ratio named)."""
    small, large = mixture_key(radii)
    ratio = large / small
    near = min(MIXTURE_FACTOR, key=lambda m: abs(m[1] / m[0] - ratio))
    lo, hi = min(MIXTURE_FACTOR.values()), max(MIXTURE_FACTOR.values())
    return (f"no kept run of this mixture (size ratio {ratio:.2g}): priced at x1, where the kept mixtures "
            f"cost x{lo:.2f}-{hi:.2f} (nearest by size ratio: {near[0]:g}/{near[1]:g} mm, ratio "
            f"{near[1] / near[0]:.2g}, x{MIXTURE_FACTOR[near]:.2f})")


def style_of(engine: str, contact_style: str) -> str:
    """The row of the table a run is priced by: the contact style for LAMMPS, the engine for
    LIGGGHTS (engines.<name>.cost_style)."""
    return engines.get(engine).cost_style(contact_style)


def kernel_ratio(cost_style: str, wet: bool, kernel: str | None = None) -> float:
    """What an atom-step of pair-loop generation `kernel` (None: the one today's decks load)
    costs over one of PRICED_KERNEL, whose runs the granmix costs are fit from; 1 for other styles."""
    if cost_style != "granmix":
        return 1.0
    if kernel is None:                   # the generation today's granmix decks load
        kernel = engines.get("lammps").kernel({"contact_style": "granmix"})
    return 1.0 if kernel == PRICED_KERNEL else KERNEL_RATIO.get(kernel, {}).get(bool(wet), 1.0)


def us_per_atom_step(contact_style: str, wet: bool, radii=None, kernel: str | None = None) -> float:
    """Cost of one atom-step of the cost style (kernel: the run's pair-loop generation, None for
    today's decks) of the mixture of these radii (m)."""
    try:
        us = US_PER_ATOM_STEP[(contact_style, bool(wet))]
    except KeyError:
        raise ValueError(f"cost: no measured cost of contact_style {contact_style!r} "
                         f"{'wet' if wet else 'dry'}") from None
    return us * kernel_ratio(contact_style, wet, kernel) * (mixture_factor(radii) if radii is not None else 1.0)


def atom_step_seconds(n_particles: float, steps: int, contact_style: str, wet: bool, radii=None,
                      kernel: str | None = None) -> float:
    """Engine core-seconds of n_particles (of the mixture of these radii, m) advanced `steps` steps
    (kernel: the pair-loop generation, None for today's decks)."""
    return n_particles * steps * us_per_atom_step(contact_style, wet, radii, kernel) * 1e-6


def core_seconds(scene, n_particles: float | None = None, longest: bool = False) -> float:
    """Engine core-seconds of one run of the scene (n_particles: the packing's count when known);
    longest: of the run lengthened to its cap (a run without a plateau, README: Run length)."""
    n = expected_particles(scene) if n_particles is None else n_particles
    steps = scene.settle_steps + scene.cap_rotate_steps if longest else scene.total_steps
    return atom_step_seconds(n, steps, style_of(scene.engine, scene.contact_style), scene.wet, scene.radius)


# what a cluster's scheduler is asked for (the Snakefile's `resources:`): the estimate with a
# margin for a slower node or a busier machine (same-scene replicates here differ up to 1.5x),
# and memory from the engines' own reports in stop 14's logs (LAMMPS 16-18 MB per rank for
# 970-1,370 atoms: about 5 kB an atom with its neighbour lists) over a Python process's 400 MB
RUNTIME_MARGIN = 2.0
MEMORY_BASE_MB, MEMORY_PER_ATOM_MB = 400, 0.01


def runtime_minutes(scene) -> int:
    """Wall minutes to request for one run: its core-seconds (lengthened to its cap) over its
    ranks, times the margin."""
    return max(10, int(RUNTIME_MARGIN * core_seconds(scene, longest=True) / max(1, scene.mpi_ranks) / 60) + 1)


def memory_mb(scene) -> int:
    """Memory to request for one run, all ranks together."""
    return int(MEMORY_BASE_MB * max(1, scene.mpi_ranks) + MEMORY_PER_ATOM_MB * expected_particles(scene))
