"""The drum wall as an STL mesh: LIGGGHTS' primitive walls do not turn, a mesh does."""
from __future__ import annotations

import math
from pathlib import Path


def segments(radius: float, smallest_radius: float, max_sagitta_fraction: float = 0.01) -> int:
    """Facets around the drum: the flat facets' sagitta R (1 - cos(pi / n)) stays below
    max_sagitta_fraction of the smallest particle radius (a faceted drum is a bumpier wall)."""
    n = math.pi / math.acos(1.0 - max_sagitta_fraction * smallest_radius / radius)
    return max(24, math.ceil(n / 4) * 4)


def drum_stl(radius: float, z0: float, z1: float, n: int) -> str:
    """A cylinder of n flat facets about the z axis from z0 to z1, normals pointing inward
    (to the bed) and vertices wound counter-clockwise about them, open at both ends: two
    triangles per facet, ASCII STL."""
    out = ["solid drum"]
    for k in range(n):
        a, b = 2 * math.pi * k / n, 2 * math.pi * (k + 1) / n
        p = [(radius * math.cos(a), radius * math.sin(a)), (radius * math.cos(b), radius * math.sin(b))]
        mid = 0.5 * (a + b)
        normal = (-math.cos(mid), -math.sin(mid), 0.0)
        (xa, ya), (xb, yb) = p
        for tri in (((xa, ya, z0), (xb, yb, z1), (xb, yb, z0)), ((xa, ya, z0), (xa, ya, z1), (xb, yb, z1))):
            out.append(f"  facet normal {normal[0]:.9e} {normal[1]:.9e} {normal[2]:.9e}")
            out.append("    outer loop")
            out += [f"      vertex {x:.12e} {y:.12e} {z:.12e}" for x, y, z in tri]
            out.append("    endloop")
            out.append("  endfacet")
    out.append("endsolid drum")
    return "\n".join(out) + "\n"


def write(path, radius: float, z0: float, z1: float, n: int) -> None:
    Path(path).write_text(drum_stl(radius, z0, z1, n))
