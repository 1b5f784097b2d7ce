"""The LIGGGHTS deck of a scene: template, material tables, the wetting-angle workaround, the
liquid content, the STL drum and the data file."""
from __future__ import annotations

import math
from pathlib import Path

from ... import packing
from .. import template_env, templates_dir
from . import mesh

FRESH_DECK = "in.liggghts"
WALL, DIVIDER, NTYPES = 3, 4, 4    # material types of the drum wall and the settling divider
TEMPLATES = templates_dir() / "liggghts"
BRIDGE_FRACTION = 1e-3             # granmix's bridge: 0.1 % of the larger sphere's volume
_LIKE_PAIR_SHARE = 1.0 - math.sqrt(0.75)   # easo: a like pair's bridge takes this of each film


def contact_angles_deg(scene) -> tuple[list[float], str]:
    """Per-type contactAngle (degrees) that gives each like pair its own angle under LIGGGHTS'
    0.5 theta_i theta_j rule, and a note of the unlike pair's angle against the scene's."""
    theta = {(b.i, b.j): math.acos(max(-1.0, min(1.0, b.law.cos_theta))) for b in scene.bridges}
    per_type = [math.degrees(math.sqrt(2.0 * theta[(t, t)])) for t in (1, 2)]
    got = 0.5 * math.radians(per_type[0]) * math.radians(per_type[1])
    note = (f"1-2 pair at {math.degrees(got):.4g} deg (granmix's rule: {math.degrees(theta[(1, 2)]):.4g} deg)"
            if abs(got - theta[(1, 2)]) > 1e-9 else "every pair at its own angle")
    return per_type + [0.0, 0.0], note


def liquid_content(scene) -> float:
    """Liquid fraction of every particle's volume such that a large-large bridge starts with
    0.1 % of a large sphere, as granmix's bridge (LIGGGHTS has one initial content for all)."""
    return BRIDGE_FRACTION / _LIKE_PAIR_SHARE


def render(scene) -> str:
    env = template_env(TEMPLATES)

    def per_type(particle, wall=None):
        return " ".join(f"{v:.6g}" for v in (particle, particle, particle if wall is None else wall, particle))

    def pair_matrix(pp, pw, pd):
        """NTYPES x NTYPES, row-major: particle pairs pp, particle-wall pw, particle-divider pd."""
        def v(i, j):
            if i <= 2 and j <= 2:
                return pp
            if WALL in (i, j):
                return pw
            return pd
        return " ".join(f"{v(i, j):.6g}" for i in range(1, NTYPES + 1) for j in range(1, NTYPES + 1))

    extra = {}
    if scene.capillary == "bridge":
        angles, note = contact_angles_deg(scene)
        theta_max = max(math.radians(a) for a in angles[:2]) ** 2 / 2
        v_max = liquid_content(scene) * _LIKE_PAIR_SHARE * 4 / 3 * math.pi * max(scene.radius) ** 3
        rupture = (1 + 0.5 * theta_max) * v_max ** (1 / 3)
        extra = {"contact_angles": " ".join(f"{a:.10g}" for a in angles), "angle_note": note,
                 "liquid_content": liquid_content(scene), "bridge_fraction": BRIDGE_FRACTION,
                 # the neighbour reach that covers the longest rupture distance
                 "max_separation_ratio": 1.0 + 1.05 * rupture / (2 * min(scene.radius))}
    return env.get_template("drum.liggghts.j2").render(
        s=scene, WALL=WALL, DIVIDER=DIVIDER, NTYPES=NTYPES, per_type=per_type, pair_matrix=pair_matrix,
        period=2 * math.pi / scene.omega, **extra)


def write(scene, outdir) -> dict:
    """Deck, initial data (4 atom types: particles, wall, divider) and the drum's STL."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    pk = packing.build(scene)
    packing.write_data(pk, scene, out / "data.init", atom_types=NTYPES)
    r_small = min(scene.radius) * (1 - scene.size_spread)
    mesh.write(out / "drum.stl", scene.drum_radius, 0.0, scene.slab_depth,
               mesh.segments(scene.drum_radius, r_small))
    (out / FRESH_DECK).write_text(render(scene))
    return pk.counts()
