"""Intensity of segregation (spec section 3) on polar and square grids about the drum axis.

Concentration is the solid-volume fraction of component 1 in a cell (volume ~ radius^3 of
the particles whose centres fall in it); cells with fewer than `min_count` particle centres
are not useful and are dropped. IS = sqrt(sum_i (C_i - C_avg)^2 / (N - 1)) over the N
useful cells, C_avg the whole bed's (sparse cells included).

Every measure is listed once, in `MEASURES`; `frame_is` computes them for one frame.

Finite-sample floor and its correction
--------------------------------------
A cell holding n particles has a concentration that fluctuates even in a perfectly mixed
bed, so raw IS never reaches 0 and its zero point depends on n (drum size, cell size,
particle count). The floor is the IS of a perfectly mixed bed made of *these* particles at
*these* positions: the (type, radius) pairs are shuffled over the particle positions.
Shuffling the pair, not the type alone, is what keeps the bed the same bed: the particle
set (how many of each size, of each type), C_avg and every cell's particle count (hence
the set of useful cells and N) are unchanged; only which particle sits where is
randomised. Shuffling types while keeping radii in place would put small-particle labels
on large-particle volumes, change C_avg and the bed's composition, and for a bimodal
mixture test a bed that cannot exist. The floor is the root mean square of IS over
`n_shuffles` such beds (seeded numpy Generator, deterministic).

Why subtract in quadrature: write C_i = mu_i + e_i, mu_i the concentration the bed's
structure puts in cell i and e_i the sampling noise of drawing the cell's n_i particles,
E[e_i] = 0, Var e_i = s_i^2, uncorrelated with the structure. Then

    E[(N-1) IS^2] = sum_i (mu_i - C_avg)^2 + 2 sum_i (mu_i - C_avg) E[e_i] + sum_i s_i^2
                  = (N-1) IS_struct^2 + sum_i s_i^2,

the cross term vanishing because E[e_i] = 0. For a shuffled bed mu_i = C_avg, so
E[(N-1) floor^2] = sum_i s_i^2 (same cells, same counts, same particles): variances add and

    IS_corr = sqrt(max(IS^2 - floor^2, 0))

removes the noise from the *sum of squares*, where it is additive; subtracting floor from
IS linearly would not (sqrt(a + b) != sqrt(a) + sqrt(b)). Caveats, both conservative:
(1) the noise of a cell whose own mean mu_i is near 0 or 1 is smaller than in a mixed
bed, so in a strongly segregated bed the correction slightly over-subtracts (by at most
floor^2, small when cells hold many particles); (2) IS^2 of one frame scatters about its
expectation by ~ sqrt(2/(N-1)) floor^2, so in a mixed bed IS^2 - floor^2 is as often
negative as positive and the clipped per-frame IS_corr keeps a positive bias of order
floor * (2/(N-1))^(1/4). The unbiased quantity is the excess variance IS^2 - floor^2
itself; average it over frames before taking the root (stats.asymptotic_corrected) when the
bed is close to mixed.
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


class Measure(NamedTuple):
    grid: str          # "radial", "sector", "polar" or "cells"
    kind: str          # "raw", "floor" or "corr"
    description: str


_GRIDS = {
    "radial": "n_radial equal-area annuli about the drum axis",
    "sector": "n_sector equal-angle sectors about the drum axis (counter-clockwise from +x)",
    "polar": "n_radial x n_sector cells (annulus x sector)",
    "cells": "square cells of side cell_size (in metres; the config gives it in large "
             "diameters), edges on multiples of cell_size from the axis, covering the disc",
}
_KINDS = {
    "raw": "IS = sqrt(sum (C_i - C_avg)^2 / (N-1)) over useful cells",
    "floor": "RMS IS over n_shuffles beds with (type, radius) pairs shuffled over the positions",
    "corr": "sqrt(max(IS^2 - floor^2, 0)): the finite-sample noise removed in quadrature",
}


def measure_name(grid: str, kind: str = "raw") -> str:
    return f"IS_{grid}" if kind == "raw" else f"IS_{grid}_{kind}"


MEASURES: dict[str, Measure] = {
    measure_name(g, k): Measure(g, k, f"{_KINDS[k]}; grid: {gd}")
    for k in _KINDS for g, gd in _GRIDS.items()
}


def measure_names(cells: bool = True, floor: bool = True) -> list[str]:
    """The keys `frame_is` returns: with cells (cell_size given) and floor (n_shuffles > 0)."""
    grids = ["radial", "sector", "polar"] + (["cells"] if cells else [])
    kinds = ["raw", "floor", "corr"] if floor else ["raw"]
    return [measure_name(g, k) for k in kinds for g in grids]


def polar_cells(x: np.ndarray, y: np.ndarray, drum_radius: float, n_radial: int,
                n_sector: int) -> tuple[np.ndarray, np.ndarray]:
    """(annulus, sector) index per particle; annuli have equal area, sectors equal angle."""
    r = np.hypot(x, y) / drum_radius
    ring = np.minimum((r ** 2 * n_radial).astype(int), n_radial - 1)
    phi = np.mod(np.arctan2(y, x), 2 * np.pi)
    sector = np.minimum((phi / (2 * np.pi) * n_sector).astype(int), n_sector - 1)
    return ring, sector


def square_cells(x: np.ndarray, y: np.ndarray, drum_radius: float,
                 cell_size: float) -> tuple[np.ndarray, int]:
    """(cell index per particle, number of cells) on a square grid covering the drum disc.

    Cell edges lie on x, y = k * cell_size (the drum axis is a cell corner), m = ceil(R/s)
    cells either side of the axis, so 2m x 2m cells cover [-R, R]^2. Centres outside (a
    particle pressed into the wall) go into the outermost cell."""
    if not cell_size > 0:
        raise ValueError(f"cell_size must be > 0, got {cell_size}")
    m = max(1, math.ceil(drum_radius / cell_size - 1e-9))
    ix = np.clip(np.floor(np.asarray(x) / cell_size).astype(int) + m, 0, 2 * m - 1)
    iy = np.clip(np.floor(np.asarray(y) / cell_size).astype(int) + m, 0, 2 * m - 1)
    return iy * (2 * m) + ix, 4 * m * m


def intensity(cell: np.ndarray, n_cells: int, is_c1: np.ndarray, volume: np.ndarray,
              min_count: int) -> tuple[float, int]:
    """IS = sqrt(sum (C_i - C_avg)^2 / (N - 1)) over useful cells; (nan, N) if N < 2."""
    count = np.bincount(cell, minlength=n_cells)
    v_all = np.bincount(cell, weights=volume, minlength=n_cells)
    v_1 = np.bincount(cell, weights=volume * is_c1, minlength=n_cells)
    useful = count >= min_count
    n = int(useful.sum())
    if n < 2:
        return float("nan"), n
    c = v_1[useful] / v_all[useful]
    c_avg = float(np.sum(volume * is_c1) / np.sum(volume))
    return float(np.sqrt(np.sum((c - c_avg) ** 2) / (n - 1))), n


def shuffles(n_particles: int, n_shuffles: int, seed=0) -> np.ndarray:
    """(n_shuffles, n_particles) permutations from a seeded Generator (or a Generator)."""
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    return rng.permuted(np.broadcast_to(np.arange(n_particles), (n_shuffles, n_particles)), axis=1)


def intensity_floor(cell: np.ndarray, n_cells: int, is_c1: np.ndarray, volume: np.ndarray,
                    min_count: int, perms: np.ndarray) -> tuple[float, int]:
    """RMS of IS over the shuffled beds: (type, radius) of particle perms[s, j] placed at the
    position of particle j. Counts per cell, hence the useful cells, are the unshuffled ones."""
    count = np.bincount(cell, minlength=n_cells)
    useful = count >= min_count
    n = int(useful.sum())
    if n < 2 or len(perms) == 0:
        return float("nan"), n
    s = len(perms)
    w1 = volume * is_c1
    idx = (cell[None, :] + n_cells * np.arange(s)[:, None]).ravel()
    v_all = np.bincount(idx, weights=volume[perms].ravel(), minlength=s * n_cells).reshape(s, n_cells)
    v_1 = np.bincount(idx, weights=w1[perms].ravel(), minlength=s * n_cells).reshape(s, n_cells)
    c = v_1[:, useful] / v_all[:, useful]
    c_avg = float(np.sum(w1) / np.sum(volume))
    is2 = np.sum((c - c_avg) ** 2, axis=1) / (n - 1)
    return float(np.sqrt(np.mean(is2))), n


def floor_corrected(raw: float, floor: float) -> float:
    """sqrt(max(raw^2 - floor^2, 0)); nan if either is nan (see the module docstring)."""
    if not (math.isfinite(raw) and math.isfinite(floor)):
        return float("nan")
    return math.sqrt(max(raw * raw - floor * floor, 0.0))


def frame_is(x, y, radius, ptype, drum_radius: float, n_radial: int, n_sector: int,
             min_count: int, *, cell_size: float | None = None, n_shuffles: int = 0,
             seed=0) -> dict[str, tuple[float, int]]:
    """{measure name: (value, number of useful cells)} for one frame.

    Always IS_radial, IS_sector, IS_polar (the raw values as before); IS_cells when
    cell_size (metres) is given; with n_shuffles > 0 also IS_<grid>_floor and
    IS_<grid>_corr for every grid computed, all grids judged on the same shuffled beds.
    The keys are `measure_names(cell_size is not None, n_shuffles > 0)`, in that order."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ring, sector = polar_cells(x, y, drum_radius, n_radial, n_sector)
    vol = np.asarray(radius, float) ** 3
    c1 = (np.asarray(ptype) == 1).astype(float)
    grids = {"radial": (ring, n_radial), "sector": (sector, n_sector),
             "polar": (ring * n_sector + sector, n_radial * n_sector)}
    if cell_size is not None:
        grids["cells"] = square_cells(x, y, drum_radius, cell_size)
    raw = {g: intensity(cell, nc, c1, vol, min_count) for g, (cell, nc) in grids.items()}
    out = {measure_name(g): v for g, v in raw.items()}
    if n_shuffles > 0:
        perms = shuffles(len(vol), n_shuffles, seed)
        floor = {g: intensity_floor(cell, nc, c1, vol, min_count, perms)
                 for g, (cell, nc) in grids.items()}
        out |= {measure_name(g, "floor"): v for g, v in floor.items()}
        out |= {measure_name(g, "corr"): (floor_corrected(raw[g][0], floor[g][0]), raw[g][1])
                for g in grids}
    return out
