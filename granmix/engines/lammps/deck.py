"""Render a Scene into the files an engine reads: deck, initial data, tables."""
from __future__ import annotations

import os
import shutil
from pathlib import Path

import numpy as np

from ... import packing
from ...capillary import BridgeLaw
from ...scene import Scene
from .. import GUARD_TRACE, DeckError, template_env, templates_dir

TEMPLATES = templates_dir() / "lammps"


def quoted_path(path) -> str:
    """A file path as one LAMMPS word: double-quoted, so a checkout path with spaces works."""
    text = str(path)
    if any(c in text for c in '"\'$#\n\r'):
        raise DeckError(f"path {text!r} cannot be quoted for LAMMPS (it contains one of \" ' $ # or a "
                        "line break): move the checkout to a plainer path")
    return f'"{text}"'


def contact_args(s: Scene, friction: float) -> str:
    """Hertz-Mindlin arguments of pair/wall granular for one friction coefficient."""
    return (f"hertz/material {s.youngs_modulus:.6g} {s.restitution:.6g} {s.poisson:.6g} "
            f"tangential mindlin NULL 1.0 {friction:.6g} damping coeff_restitution")


def _hertz_history_args(s: Scene, friction: float) -> str:
    h = s.hertz_history
    return (f"{h['kn']:.6g} {h['kt']:.6g} {h['gamma_n']:.6g} {h['gamma_t']:.6g} {friction:.6g} 1")


def granmix_style(s: Scene) -> str:
    """pair_style arguments of granmix/contact: slots, and the bridge model of a wet scene."""
    args = f"granmix/contact {s.contact_slots}"
    if s.capillary == "bridge":
        args += f" bridge {s.gamma:.10g}"
        if s.viscosity > 0:
            args += f" viscosity {s.viscosity:.6g} {s.viscous_min_gap:.6g}"
        if s.bridge_volume_radius > 0:
            args += f" volume_radius {s.bridge_volume_radius:.10g}"
    return args


def granmix_coeffs(s: Scene) -> list[str]:
    """pair_coeff lines of granmix/contact: Hertz-Mindlin material per type pair, and the
    wetting cosine of each pair's bridge."""
    cos = {(b.i, b.j): b.law.cos_theta for b in s.bridges}
    lines = []
    for i, j in ((1, 1), (1, 2), (2, 2)):
        line = (f"pair_coeff      {i} {j} {s.youngs_modulus:.6g} {s.restitution:.6g} {s.poisson:.6g} "
                f"{s.friction:.6g}")
        if s.capillary == "bridge":
            line += f" {cos[(i, j)]:.10g}"
        lines.append(line)
    return lines


def dry_pair_style(s: Scene) -> tuple[str, str]:
    """(pair_style arguments, pair_coeff * * arguments) of a dry deck."""
    if s.contact_style == "hertz_history":
        return f"gran/hertz/history {_hertz_history_args(s, s.friction)}", ""
    return "granular", contact_args(s, s.friction)


def wall_args(s: Scene, friction: float) -> str:
    """Arguments of fix wall/gran[/region] after the group: the contact law of the walls."""
    if s.contact_style == "hertz_history":
        return f"hertz/history {_hertz_history_args(s, friction)}"
    return f"granular {contact_args(s, friction)}"


def drum_wall_args(s: Scene) -> str:
    """Material arguments of fix granmix/drum: the particles' Hertz-Mindlin law, wall friction."""
    return f"{s.youngs_modulus:.6g} {s.restitution:.6g} {s.poisson:.6g} {s.wall_friction:.6g}"


def table_section(law: BridgeLaw, key: str, n: int, spread: float = 0.0) -> tuple[str, float]:
    """A LAMMPS pair-table section for the law; returns (text, cutoff).

    The table runs from an overlap of half the smaller radius of the smallest
    pair the size spread allows (LAMMPS stops with an error below it: no sane
    overlap gets there) to contact + rupture distance, with constant force in
    overlap. LAMMPS' sign: positive force is repulsive, so the bridge is negative.
    """
    contact = law.R_i + law.R_j
    r_lo = (contact - 0.5 * min(law.R_i, law.R_j)) * (1 - spread)
    r_hi = contact + law.rupture_distance
    r = np.linspace(r_lo, r_hi, n)
    f_attr = law.force(r - contact)
    f_attr[-1] = 0.0              # the bridge is gone at the cutoff
    # E(r) = -int_r^rhi F_attr dr', trapezoid from the outer end
    seg = 0.5 * (f_attr[1:] + f_attr[:-1]) * np.diff(r)
    energy = -np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]])
    lines = [f"# Willett bridge: R_eff={law.R_eff:.6g} m cos={law.cos_theta:.6f} "
             f"V={law.volume:.6g} m3 s_rup={law.rupture_distance:.6g} m F_c={law.contact_force:.6g} N",
             key, f"N {n} R {r_lo:.10g} {r_hi:.10g}", ""]
    lines += [f"{k + 1} {r[k]:.10g} {energy[k]:.10g} {-f_attr[k]:.10g}" for k in range(n)]
    return "\n".join(lines) + "\n", r_hi


def capillary_tables(s: Scene) -> tuple[str, dict]:
    texts, cutoffs = [], {}
    for b in s.bridges:
        text, cut = table_section(b.law, f"CAP_{b.i}_{b.j}", s.table_points, s.size_spread)
        texts.append(text)
        cutoffs[(b.i, b.j)] = cut
    return "\n".join(texts), cutoffs


def render_deck(s: Scene, cutoffs: dict | None = None, plugin_path: str | None = None,
                resume: bool = False) -> str:
    """The deck of a fresh run, or (resume) the one that continues from `-var checkpoint FILE`."""
    return template_env(TEMPLATES).get_template("drum.lammps.j2").render(
        s=s, contact=lambda mu: contact_args(s, mu), wall=lambda mu: wall_args(s, mu),
        dry_pair=dry_pair_style(s), granmix_style=granmix_style(s), granmix_coeffs=granmix_coeffs(s),
        drum_wall=drum_wall_args(s),
        cutoffs=cutoffs or {}, plugin=plugin_path and quoted_path(plugin_path),
        resume=resume, guard_trace=GUARD_TRACE)


def needs_plugin(capillary: str | None, contact_style: str) -> bool:
    """The deck loads granmix's plugin: for its bridges or its contact kernel."""
    return capillary == "bridge" or contact_style == "granmix"


PLUGIN_COPY = "granmix_bridge.so"   # the plugin beside the deck: the folder names no path outside itself


def write(s: Scene, outdir: str | Path, plugin_path: str | None = None) -> dict:
    """Write deck, data file and (wet) tables; returns the particle counts. plugin_path: the
    built plugin, for a deck that loads it (needs_plugin); it is copied into the folder and the
    deck loads that copy by a relative path, so a simulation folder can be moved elsewhere."""
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    cutoffs = {}
    if s.capillary == "table":
        text, cutoffs = capillary_tables(s)
        (out / "capillary.table").write_text(text)
    if needs_plugin(s.capillary, s.contact_style) and plugin_path is None:
        raise DeckError(f"simulation {s.sim}: its deck loads granmix's plugin: build it first (plugin.build)")
    if needs_plugin(s.capillary, s.contact_style):
        tmp = out / f".{PLUGIN_COPY}.tmp"
        shutil.copyfile(plugin_path, tmp)
        tmp.chmod(0o755)
        os.replace(tmp, out / PLUGIN_COPY)      # a new file: a process that has the old one loaded keeps it
        plugin_path = f"./{PLUGIN_COPY}"         # the engine runs in the folder
    pk = packing.build(s)
    packing.write_data(pk, s, out / "data.init")
    (out / "in.lammps").write_text(render_deck(s, cutoffs, plugin_path))
    (out / "resume.lammps").write_text(render_deck(s, cutoffs, plugin_path, resume=True))
    return pk.counts()
