"""How soft a scene's particles may be: the largest overlap its bed's own load causes.

A softened DEM bed overlaps most where its weight is carried by its smallest particles: a
large particle's share of the bed's pressure at the drum bottom, rho phi g R (2 R_large)^2,
and its bridge to the small particle it rests on, pressed through one contact of two of the
smallest particles, plus their own bridge. The Hertz overlap under that force (`load_overlap`, over the smallest radius) scales as
E^(-2/3) (the load does not depend on E), and the largest overlap a run sees is a measured
multiple of it (`benchmarks/overlap_calibration.py`, docs/benchmarks/overlap_calibration.md:
every kept run's largest overlap over its load_overlap, size ratios 1 to 1.9, dry and wet; the
4:1 wet 4d at 1 MPa, the one bed of that ratio measured, had 2.0, docs/results/overlaps_4d_1MPa):

- TAIL_TYPICAL, the median multiple: a scene whose load_overlap x this exceeds the overlap
  guard is expected to trip it and is refused before it runs;
- TAIL_ENVELOPE, the largest multiple measured, rounded up: the profile rule `bed_load` stiffens
  a case just enough that even this multiple stays at the guard.

The 4:1 fines beds (4a-4j) are the ones the rule concerns: a 1 mm particle's load on 0.25 mm
ones. At E = 1 MPa their load_overlap is 0.15-0.17 (3x the 1.9:1 beds'); the wet 4d bed tripped
the guard within a quarter revolution (README: Bed load).

Both tails are of the real overlap (each pair's over its smaller radius, at the dump frames):
what `measure`'s exact guard checks on every frame. The deck's guard reads (2 r_min - d_min) /
r_min of like pairs, never more than that, but 10x as often as frames are written. The 4:1
wet bed's tail grew from 2.0 (1.6 revolutions at 1 MPa) to 2.9 (1.95 at 3.7 MPa): the
envelope is not a luxury there.
"""
from __future__ import annotations

import math

from . import timestep

TAIL_TYPICAL = 2.3      # median of largest overlap / load_overlap over kept runs (tested against the csv)
TAIL_ENVELOPE = 3.6     # their largest, rounded up
MEASURED_SIZE_RATIOS = (1.0, 4.0)   # the size ratios those runs span: beyond, the tails are extrapolated


def beyond_measured(size_ratio: float) -> str:
    """What `estimate` says of a pair whose size ratio no measured tail covers ("" inside)."""
    lo, hi = MEASURED_SIZE_RATIOS
    if lo - 1e-9 <= size_ratio <= hi + 1e-9:
        return ""
    return (f"size ratio {size_ratio:.3g} beyond the measured overlap tails ({lo:g}-{hi:g}): its guard "
            "margin is extrapolated, and its first run is the check (README: Bed load)")


def load_overlap(radii_min: tuple[float, float], r_large: float, densities: tuple[float, float],
                 packing: float, drum_radius: float, youngs: float, poisson: float,
                 bridge_force: float = 0.0) -> float:
    """Hertz overlap (over the smallest radius) of two of the smallest particles carrying one
    large particle's share of the bed pressure at the bottom of the half-filled drum (the bed
    there is one drum radius deep), plus `bridge_force`: the pulls of the bridges on that
    path (scene.load_overlap)."""
    r_small = min(radii_min)
    pressure = 0.5 * sum(densities) * packing * timestep.G * drum_radius     # equal solid volumes
    force = pressure * (2.0 * r_large) ** 2 + bridge_force
    return timestep.hertz_static_overlap(r_small, r_small, youngs, poisson, force) / r_small


def modulus_for(overlap_at: float, youngs: float, bound: float) -> float:
    """The softest E (2 significant figures, rounded up) at which an overlap of `overlap_at`
    at `youngs` shrinks to `bound`: overlap ~ E^(-2/3) at a fixed load."""
    need = youngs * (overlap_at / bound) ** 1.5
    if need <= youngs:
        return youngs
    step = 10.0 ** (math.floor(math.log10(need)) - 1)
    return math.ceil(need / step - 1e-9) * step
