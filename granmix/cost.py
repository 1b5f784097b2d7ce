"""What a simulation costs in engine core-seconds: `estimate` and the DAG's longest-first order
read it here (and a cluster profile's resource requests should, #14).

core-seconds = N x (settle + rotate steps) x the cost of one atom-step of its contact style,
dry or wet. The costs are those of granmix's own decks inside `snakemake -j2` on this 2-core
machine class: both cores busy, guards, dumps and checkpoints included. They are the median
us per atom-step of every kept run of the workflow (docs/results/*/sims, each run.json's
wall_s / (steps x N)), recomputed with `benchmarks/estimate_calibration.py`, which writes
every run's measured and estimated time to docs/benchmarks/estimate_calibration.{csv,md};
tests/test_cost.py checks these numbers against that table. Caveats: the runs behind each
style were made under different loads of a shared machine (the pair granular runs with more
of it), and the largest kept scene holds 3,093 particles, so the 26,500-particle 4:1 scenes of
`overnight` are an extrapolation. The cost per atom-step grows with the size ratio: estimated
before the run from 6 runs, stop 12's `all` took 0.82-0.87x the estimate for 3a and 5a (1:1,
1.1:1), 1.07-1.33x for 4b and 4c (1.9:1, 1.3:1); a size-ratio term is the next refinement. `hertz_history` (dry only, never
run by the workflow's kept results) is pair granular's cost times the ratio of the two in
docs/benchmarks/contact_kernel.md (0.228 / 0.393 at N = 2000)."""
from __future__ import annotations

from .config import expected_count_of_radii

# (contact_style, wet) -> us per atom-step (medians, see the module docstring)
US_PER_ATOM_STEP = {
    ("granular", False): 0.546,     # 16 runs, 0.33-0.72
    ("granular", True): 0.619,      # 40 runs, 0.36-0.92
    ("granmix", False): 0.284,      # 12 runs, 0.21-0.36
    ("granmix", True): 0.335,       # 20 runs, 0.22-0.40
}
US_PER_ATOM_STEP[("hertz_history", False)] = round(US_PER_ATOM_STEP[("granular", False)] * 0.228 / 0.393, 3)


def expected_particles(scene) -> float:
    """The count the packing aims at (config.expected_count) from the scene's own fields."""
    return expected_count_of_radii(scene.drum_radius, scene.radius, scene.slab_depth, scene.packing_fraction,
                                   scene.size_spread)


def us_per_atom_step(contact_style: str, wet: bool) -> float:
    try:
        return US_PER_ATOM_STEP[(contact_style, bool(wet))]
    except KeyError:
        raise ValueError(f"cost: no measured cost of contact_style {contact_style!r} "
                         f"{'wet' if wet else 'dry'}") from None


def atom_step_seconds(n_particles: float, steps: int, contact_style: str, wet: bool) -> float:
    """Engine core-seconds of n_particles advanced `steps` steps."""
    return n_particles * steps * us_per_atom_step(contact_style, wet) * 1e-6


def core_seconds(scene, n_particles: float | None = None) -> float:
    """Engine core-seconds of one run of the scene (n_particles: the packing's count when known)."""
    n = expected_particles(scene) if n_particles is None else n_particles
    return atom_step_seconds(n, scene.total_steps, scene.contact_style, scene.wet)
