"""Initial state of the experiments: component 1 left, component 2 right, equal solid volumes.

Particles start on a loose hexagonal lattice (no overlaps) filling each half of
the drum from the bottom; the deck lets them settle behind a divider at x = 0
before the drum turns, as in the paper's fully segregated start.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .scene import Scene

GAP = 1.01          # lattice spacing over the largest diameter of a component


class PackingError(ValueError):
    pass


@dataclass
class Packing:
    type: np.ndarray      # 1 or 2
    radius: np.ndarray    # m
    density: np.ndarray   # kg/m^3
    pos: np.ndarray       # (N, 3) m

    @property
    def n(self) -> int:
        return len(self.type)

    def solid_volume(self, t: int) -> float:
        return float(np.sum(4 / 3 * math.pi * self.radius[self.type == t] ** 3))

    def counts(self) -> dict:
        """What scene.json records of the packing an engine's deck starts from."""
        return {"n_particles": self.n, "n_type1": int((self.type == 1).sum()), "n_type2": int((self.type == 2).sum()),
                "solid_volume_1": self.solid_volume(1), "solid_volume_2": self.solid_volume(2)}


def sample_radii(rng: np.random.Generator, R: float, spread: float, volume: float) -> np.ndarray:
    """Uniform radii in R(1 +- spread) until their solid volume reaches `volume`."""
    mean_v = 4 / 3 * math.pi * R ** 3 * (1 + spread ** 2)
    n_guess = int(volume / mean_v * 1.2) + 16
    r = R * (1 + spread * rng.uniform(-1, 1, n_guess))
    cum = np.cumsum(4 / 3 * math.pi * r ** 3)
    n = int(np.searchsorted(cum, volume)) + 1
    if n > len(r):
        raise PackingError("radius sampling fell short")       # cannot happen with 1.2x
    return r[:n]


def _layering(slab: float, a: float) -> tuple[int, float]:
    """Densest (layers, in-plane spacing) of hexagonal layers stacked AB in a periodic slab.

    Adjacent layers are offset by b/sqrt(3) in plane, so layers closer than one
    diameter still clear each other when b^2/3 + dz^2 >= a^2.
    """
    best = (0.0, 0, 0.0)
    for nz in range(1, int(2 * slab / a) + 2):
        dz = slab / nz
        if nz > 1 and dz < a and (nz % 2 or (nz > 2 and 2 * dz < a)):
            continue           # AB stacking needs an even count, and A-A layers a diameter apart
        b = a if (nz == 1 or dz >= a) else max(a, math.sqrt(3 * (a * a - dz * dz)))
        if nz == 1 and slab < a:
            raise PackingError("slab thinner than one particle layer")
        best = max(best, (nz / b ** 2, nz, b))
    return best[1], best[2]


def lattice_sites(drum_radius: float, slab: float, r_max: float, side: int) -> np.ndarray:
    """Hexagonal sites in one half of the drum (side -1 left, +1 right), lowest first."""
    a = 2 * r_max * GAP
    nz, b = _layering(slab, a)
    dz = slab / nz
    dy = b * math.sqrt(3) / 2
    pts = []
    for layer in range(nz):
        shift = (0.5 * b, dy / 3) if (layer % 2 and dz < a) else (0.0, 0.0)
        z = (layer + 0.5) * dz
        for k, y in enumerate(np.arange(-drum_radius, drum_radius, dy) + shift[1]):
            for x in np.arange(0.5 * a + (0.5 * b if k % 2 else 0.0) + shift[0], drum_radius, b):
                if math.hypot(x, y) <= drum_radius - r_max * GAP:
                    pts.append((side * x, y, z))
    pts = np.array(pts).reshape(-1, 3)
    order = np.lexsort((np.abs(pts[:, 0]), pts[:, 1]))        # bottom first, then inner
    return pts[order]


def check_fits(scene: Scene) -> None:
    """Raise PackingError (one line, naming the case) if the start cannot be built."""
    bed = 0.5 * math.pi * scene.drum_radius ** 2 * scene.slab_depth
    for t, side in ((1, -1), (2, +1)):
        R = scene.radius[t - 1]
        need = 0.5 * scene.packing_fraction * bed / (4 / 3 * math.pi * R ** 3 * (1 + scene.size_spread ** 2))
        sites = len(lattice_sites(scene.drum_radius, scene.slab_depth, R * (1 + scene.size_spread), side))
        if sites < 1.02 * need:
            raise PackingError(
                f"config.yaml: case {scene.sim}: profile {scene.profile}: packing_fraction = "
                f"{scene.packing_fraction:g}: about {need:.0f} particles of type {t} do not fit in "
                f"half the drum ({sites} lattice sites); lower it or enlarge the drum")


def build(scene: Scene) -> Packing:
    rng = np.random.default_rng(scene.seed)
    bed = 0.5 * math.pi * scene.drum_radius ** 2 * scene.slab_depth
    per_component = 0.5 * scene.packing_fraction * bed
    types, radii, dens, pos = [], [], [], []
    for t, side in ((1, -1), (2, +1)):
        R = scene.radius[t - 1]
        r = sample_radii(rng, R, scene.size_spread, per_component)
        r_max = R * (1 + scene.size_spread)
        sites = lattice_sites(scene.drum_radius, scene.slab_depth, r_max, side)
        if len(sites) < len(r):
            raise PackingError(
                f"config.yaml: case {scene.sim}: profile {scene.profile}: packing_fraction = "
                f"{scene.packing_fraction:g}: {len(r)} particles of type {t} do not fit in half "
                f"the drum ({len(sites)} lattice sites); lower it or enlarge the drum")
        p = sites[: len(r)].copy()
        jitter = 0.5 * (2 * r_max * (GAP - 1)) * 0.4
        p[:, :2] += rng.uniform(-jitter, jitter, (len(r), 2))
        types.append(np.full(len(r), t)); radii.append(r)
        dens.append(np.full(len(r), scene.density[t - 1])); pos.append(p)
    return Packing(np.concatenate(types), np.concatenate(radii), np.concatenate(dens),
                   np.concatenate(pos))


def write_data(pk: Packing, scene: Scene, path, atom_types: int = 2) -> None:
    """Data file of the LAMMPS family (LAMMPS atom_style sphere, LIGGGHTS granular): id type
    diameter density x y z. atom_types: more than the two particle types when an engine gives
    its walls a material type of their own."""
    half = scene.drum_radius * 1.02
    lines = ["granmix initial state (SI)", "", f"{pk.n} atoms", f"{atom_types} atom types", "",
             f"{-half:.10g} {half:.10g} xlo xhi", f"{-half:.10g} {half:.10g} ylo yhi",
             f"0 {scene.slab_depth:.10g} zlo zhi", "", "Atoms # sphere", ""]
    for k in range(pk.n):
        x, y, z = pk.pos[k]
        lines.append(f"{k + 1} {pk.type[k]} {2 * pk.radius[k]:.10g} {pk.density[k]:.10g} "
                     f"{x:.10g} {y:.10g} {z:.10g}")
    with open(path, "w") as fh:
        fh.write("\n".join(lines) + "\n")
