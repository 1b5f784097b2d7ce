"""Overlaps between spheres in a dump frame: the check that a stiffness and timestep were sane."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def near_pairs(pos: np.ndarray, radius: np.ndarray, slab_depth: float,
               half_width: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(i, j, d, dist) of every pair closer than two of the largest radii (periodic in z):
    d the minimum-image vector from i to j, dist its length."""
    shifted = pos.copy()
    shifted[:, :2] += half_width                      # the tree wants coordinates in [0, box)
    shifted[:, 2] = np.mod(shifted[:, 2], slab_depth)
    box = np.array([4 * half_width, 4 * half_width, slab_depth])
    tree = cKDTree(shifted, boxsize=box)
    pairs = tree.query_pairs(2.0 * radius.max(), output_type="ndarray").reshape(-1, 2)
    i, j = pairs[:, 0], pairs[:, 1]
    d = shifted[j] - shifted[i]
    d[:, 2] -= slab_depth * np.round(d[:, 2] / slab_depth)
    return i, j, d, np.linalg.norm(d, axis=1)


def overlaps(pos: np.ndarray, radius: np.ndarray, slab_depth: float, half_width: float) -> np.ndarray:
    """Overlap of every touching pair over the smaller radius (periodic in z)."""
    i, j, _, dist = near_pairs(pos, radius, slab_depth, half_width)
    gap = dist - radius[i] - radius[j]
    return -gap[gap < 0] / np.minimum(radius[i], radius[j])[gap < 0]


class OverlapStats:
    """Largest and 99th-percentile overlap over all sampled frames, in memory that does not grow
    with the frames: the largest exactly, the percentile from a histogram of log-spaced bins
    (1e-9 to 10 of the smaller radius, 0.5 % wide: the percentile to 0.5 %)."""
    EDGES = np.geomspace(1e-9, 10.0, int(np.log(1e10) / np.log(1.005)) + 1)

    def __init__(self):
        self.counts = np.zeros(len(self.EDGES) + 1, dtype=np.int64)
        self.largest, self.n, self.frames = 0.0, 0, 0

    def add(self, values: np.ndarray) -> None:
        self.frames += 1
        if values.size:
            self.largest = max(self.largest, float(values.max()))
            self.n += values.size
            self.counts += np.bincount(np.searchsorted(self.EDGES, values), minlength=len(self.counts))

    def summary(self) -> dict:
        if self.n == 0:
            return {"max_overlap": 0.0, "p99_overlap": 0.0, "frames_sampled": self.frames}
        k = int(np.searchsorted(np.cumsum(self.counts), 0.99 * self.n))     # the bin holding p99
        lo = self.EDGES[k - 1] if k > 0 else 0.0
        hi = self.EDGES[k] if k < len(self.EDGES) else self.largest
        return {"max_overlap": self.largest, "p99_overlap": float(min(np.sqrt(lo * hi) if lo > 0 else hi, self.largest)),
                "frames_sampled": self.frames}
