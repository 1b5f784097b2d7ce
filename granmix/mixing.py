"""Intensity of segregation (spec section 3) on a polar grid about the drum axis.

Concentration is the solid-volume fraction of component 1 in a cell; cells with
fewer than `min_count` particle centres are not useful and are dropped.
"""
from __future__ import annotations

import numpy as np


def polar_cells(x: np.ndarray, y: np.ndarray, drum_radius: float, n_radial: int,
                n_sector: int) -> tuple[np.ndarray, np.ndarray]:
    """(annulus, sector) index per particle; annuli have equal area, sectors equal angle."""
    r = np.hypot(x, y) / drum_radius
    ring = np.minimum((r ** 2 * n_radial).astype(int), n_radial - 1)
    phi = np.mod(np.arctan2(y, x), 2 * np.pi)
    sector = np.minimum((phi / (2 * np.pi) * n_sector).astype(int), n_sector - 1)
    return ring, sector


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


def frame_is(x, y, radius, ptype, drum_radius: float, n_radial: int, n_sector: int,
             min_count: int) -> dict[str, tuple[float, int]]:
    """IS on radial, sector and combined radial x sector cells for one frame."""
    ring, sector = polar_cells(x, y, drum_radius, n_radial, n_sector)
    vol = radius ** 3
    c1 = (ptype == 1).astype(float)
    return {
        "IS_radial": intensity(ring, n_radial, c1, vol, min_count),
        "IS_sector": intensity(sector, n_sector, c1, vol, min_count),
        "IS_polar": intensity(ring * n_sector + sector, n_radial * n_sector, c1, vol, min_count),
    }
