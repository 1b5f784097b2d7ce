"""LIGGGHTS 3.8 from Debian: decks from templates/liggghts, an STL drum, its log and errors.

What it offers granmix differs from LAMMPS in three places, each stated in the deck:
- the capillary force is its own (easo/capillary/viscous: Soulie's force, Lian's rupture, liquid
  carried by the particles and shared out when a bridge breaks), not granmix's Willett bridge;
- a pair's wetting angle is 0.5 theta_i theta_j (radians) of per-type values given in degrees
  (measured, tests/test_liggghts.py): each type gets sqrt(2 theta_ii), so like pairs have
  their own angle exactly and an unlike pair the geometric mean of the two;
- no resume: a killed run starts over. Measured (smoke 4c and 4i, a restart at step 15,000 read
  back): the mesh comes back exactly where it was, but the trajectory departs from the
  uninterrupted run's by 1e-5 to 8e-5 m within 960 steps, dry and wet (its restart does not
  bring back every contact state), so a resumed result would depend on where it was killed;
  LIGGGHTS' `time` also restarts at 0.
"""
from __future__ import annotations

import functools
import os
import shutil
import signal
import subprocess
import time
from pathlib import Path

from .. import EngineError, GuardTripped, dies_with_caller, last_thermo as _last_thermo
from ... import packing
from .deck import FRESH_DECK, NTYPES  # noqa: F401  (the interface's FRESH_DECK; NTYPES for tests)

NAME = "liggghts"
RESUME_DECK = None
LOG = "log.liggghts"
LOGS = "log*.liggghts"
SCREEN = "screen.liggghts"         # its stdout: `-screen none` segfaults once a mesh is read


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
    if scene.lengthens:
        return "engine", ("granmix does not continue a finished LIGGGHTS run (no resume deck), so it cannot "
                          "lengthen one toward its plateau: set revolutions_cap: 0 for LIGGGHTS")
    if scene.capillary == "bridge" and scene.bridge_volume_radius > 0:
        return "engine", ("LIGGGHTS' one liquid content gives each bridge the liquid of its own pair, not one "
                          "volume for all: set bridge_volume: pair")
    return None


def build_id(scene: dict) -> str | None:
    """No plugin: Debian's build is the version."""
    return None


def cost_style(contact_style: str) -> str:
    """The row of the cost model (granmix/cost.py): LIGGGHTS' own kernels, whatever LAMMPS style."""
    return "liggghts"


def drum_wall(scene: dict) -> str:
    return "mesh/surface + move/mesh"


def kernel(scene: dict) -> None:
    return None                          # LIGGGHTS' own pair styles


def write(scene, outdir) -> dict:
    """Deck, initial data and STL drum of one simulation (deck.py); the particle counts."""
    from . import deck
    return deck.write(scene, outdir)


def inputs(scene) -> list[Path]:
    """The code whose output reaches LIGGGHTS: the template, its renderer, the mesh and the packing."""
    from . import deck
    here = Path(__file__).resolve().parent
    return sorted(deck.TEMPLATES.glob("*.j2")) + [here / "deck.py", here / "mesh.py", Path(packing.__file__)]


def error_from_log(text: str) -> str | None:
    for line in text.splitlines():
        if line.startswith("ERROR") or " ERROR:" in line or "ORTE_ERROR_LOG" in line:
            return line.strip()
    return None


DONE = "granmix: done"             # the deck's last line (a LIGGGHTS log has no closing summary)


def call_completed(log_text: str) -> bool:
    return DONE in log_text[-500:]


def guard_trace(sim_dir, last_step: int) -> None:
    """Its decks have no in-run overlap guard (granmix's measure checks every frame)."""
    return None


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
        proc = subprocess.run(dies_with_caller(command(deck, log_name, ranks)), cwd=workdir, env=env, stdout=screen,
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
        if "Lost atoms" in tail:             # a guard, as LAMMPS' (the scene, not the engine)
            raise GuardTripped(f"LIGGGHTS failed{where} (exit {proc.returncode}): guard lost_atoms tripped: "
                               f"{tail}; particles left the drum, usually a timestep too large for the stiffness")
        raise EngineError(f"LIGGGHTS failed{where} (exit {proc.returncode}): {tail}")
    return wall
