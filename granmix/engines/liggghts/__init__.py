"""LIGGGHTS 3.8 from Debian: decks from templates/liggghts, an STL drum, its log and errors.

What it offers granmix differs from LAMMPS in three places, each stated in the deck:
- the capillary force is its own (easo/capillary/viscous: Soulie's force, Lian's rupture, liquid
  carried by the particles and shared out when a bridge breaks), not granmix's Willett bridge;
- a pair's wetting angle is 0.5 theta_i theta_j (radians) of per-type values given in degrees
  (measured, tests/test_liggghts.py): each type gets sqrt(2 theta_ii), so like pairs have
  their own angle exactly and an unlike pair the geometric mean of the two;
- no resume: LIGGGHTS restarts do not carry a moving mesh's state, so a killed run starts over.
"""
from __future__ import annotations

import functools
import math
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

import jinja2

from .. import EngineError, last_thermo as _last_thermo
from ... import packing
from . import mesh

NAME = "liggghts"
FRESH_DECK = "in.liggghts"
RESUME_DECK = None
LOG = "log.liggghts"
LOGS = "log*.liggghts"
SCREEN = "screen.liggghts"         # its stdout: `-screen none` segfaults once a mesh is read
WALL, DIVIDER, NTYPES = 3, 4, 4    # material types of the drum wall and the settling divider
TEMPLATES = Path(__file__).resolve().parents[3] / "templates" / "liggghts"
BRIDGE_FRACTION = 1e-3             # granmix's bridge: 0.1 % of the larger sphere's volume
_LIKE_PAIR_SHARE = 1.0 - math.sqrt(0.75)   # easo: a like pair's bridge takes this of each film


def missing() -> str | None:
    if shutil.which("liggghts") is None:
        return "LIGGGHTS is not installed: `apt-get install liggghts` (Debian; make install does it as root)"
    return None


@functools.cache
def version() -> str:
    try:
        out = subprocess.run(["dpkg-query", "-W", "-f", "${Version}", "liggghts"], capture_output=True,
                             text=True, timeout=30)
        return out.stdout.strip() or "unknown"
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def unsupported(scene) -> tuple[str, str] | None:
    """(the knob to change, why) for what LIGGGHTS cannot run of a scene, else None."""
    if scene.capillary == "table":
        return "engine", "LIGGGHTS has no tabulated capillary force: use capillary: bridge (its easo/capillary/viscous)"
    if scene.viscosity > 0:
        return "engine", ("easo/capillary/viscous's viscous force is not granmix's Nase force: set "
                          "bridge_viscosity: false for LIGGGHTS")
    if scene.contact_style == "hertz_history":
        return "engine", "LIGGGHTS runs Hertz-Mindlin from the material (contact_style granmix or granular), not hertz_history"
    return None


def build_id(scene: dict) -> str | None:
    """No plugin: Debian's build is the version."""
    return None


def cost_style(contact_style: str) -> str:
    """The row of the cost model (granmix/cost.py): LIGGGHTS' own kernels, whatever LAMMPS style."""
    return "liggghts"


def drum_wall(scene: dict) -> str:
    return "mesh/surface + move/mesh"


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
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(TEMPLATES), undefined=jinja2.StrictUndefined,
                             trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True)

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
    return {"n_particles": pk.n, "n_type1": int((pk.type == 1).sum()), "n_type2": int((pk.type == 2).sum()),
            "solid_volume_1": pk.solid_volume(1), "solid_volume_2": pk.solid_volume(2)}


def inputs(scene) -> list[Path]:
    here = Path(__file__).resolve().parent
    return sorted(TEMPLATES.glob("*.j2")) + [here / "__init__.py", here / "mesh.py", Path(packing.__file__)]


def error_from_log(text: str) -> str | None:
    for line in text.splitlines():
        if line.startswith("ERROR") or " ERROR:" in line or "ORTE_ERROR_LOG" in line:
            return line.strip()
    return None


DONE = "granmix: done"             # the deck's last line (a LIGGGHTS log has no closing summary)


def call_completed(log_text: str) -> bool:
    return DONE in log_text[-500:]


def last_thermo(log_text: str) -> dict:
    """The last thermo row; LIGGGHTS heads a variable's column without its v_ (status reads v_rev)."""
    return {("v_" + k if k == "rev" else k): v for k, v in _last_thermo(log_text).items()}


def checkpoint_unreadable(message: str) -> bool:
    return False


def resume_log(k: int) -> str:
    raise EngineError("granmix does not resume LIGGGHTS runs")


# Debian's LIGGGHTS is an OpenMPI build: its own launcher, never the lammps wheel's MPICH
# mpirun that comes first on the PATH of the venv
MPIRUN = "/usr/bin/mpirun.openmpi"


def command(deck, log_name: str, ranks: int = 1) -> list[str]:
    cmd = [shutil.which("liggghts") or "liggghts", "-in", Path(deck).name, "-log", log_name]
    if ranks > 1:
        cmd = [MPIRUN, "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
    return cmd


def run(deck, workdir, log_name: str = LOG, ranks: int = 1, label: str = "",
        variables: dict | None = None) -> float:
    """Run a deck in workdir; returns wall seconds, raises EngineError with LIGGGHTS' message."""
    if variables:
        raise EngineError("granmix passes no variables to LIGGGHTS decks")
    why = missing()
    if why:
        raise EngineError(f"LIGGGHTS{' for ' + label if label else ''}: {why}")
    workdir = Path(workdir)
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    with open(workdir / SCREEN, "w") as screen:
        proc = subprocess.run(command(deck, log_name, ranks), cwd=workdir, env=env, stdout=screen,
                              stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - t0
    where = f" for {label}" if label else ""
    if proc.returncode < 0:
        raise EngineError(f"LIGGGHTS{where} was stopped by {signal.Signals(-proc.returncode).name}")
    log = (workdir / log_name).read_text(errors="replace") if (workdir / log_name).exists() else ""
    screen_text = (workdir / SCREEN).read_text(errors="replace")
    msg = error_from_log(log) or error_from_log(screen_text)
    if proc.returncode != 0 or msg or not call_completed(log):
        tail = msg or (screen_text.strip().splitlines() or ["(no message)"])[-1]
        if "Lost atoms" in tail:
            tail += "; particles left the drum, usually a timestep too large for the stiffness"
        raise EngineError(f"LIGGGHTS failed{where} (exit {proc.returncode}): {tail}")
    return wall
