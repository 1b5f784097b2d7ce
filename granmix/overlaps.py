"""Overlaps between spheres in a dump frame: the check that a stiffness and timestep were sane."""
from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree


def overlaps(pos: np.ndarray, radius: np.ndarray, slab_depth: float, half_width: float) -> np.ndarray:
    """Overlap of every touching pair over the smaller radius (periodic in z)."""
    shifted = pos.copy()
    shifted[:, :2] += half_width                      # the tree wants coordinates in [0, box)
    shifted[:, 2] = np.mod(shifted[:, 2], slab_depth)
    box = np.array([4 * half_width, 4 * half_width, slab_depth])
    tree = cKDTree(shifted, boxsize=box)
    pairs = tree.query_pairs(2.0 * radius.max(), output_type="ndarray")
    if len(pairs) == 0:
        return np.zeros(0)
    i, j = pairs[:, 0], pairs[:, 1]
    d = shifted[j] - shifted[i]
    d[:, 2] -= slab_depth * np.round(d[:, 2] / slab_depth)
    gap = np.linalg.norm(d, axis=1) - radius[i] - radius[j]
    ov = -gap[gap < 0] / np.minimum(radius[i], radius[j])[gap < 0]
    return ov


def overlap_summary(frames_overlaps: list[np.ndarray]) -> dict:
    """Largest and 99th-percentile overlap over all sampled frames."""
    allv = np.concatenate(frames_overlaps) if frames_overlaps else np.zeros(0)
    if allv.size == 0:
        return {"max_overlap": 0.0, "p99_overlap": 0.0, "frames_sampled": len(frames_overlaps)}
    return {"max_overlap": float(allv.max()), "p99_overlap": float(np.percentile(allv, 99)),
            "frames_sampled": len(frames_overlaps)}
