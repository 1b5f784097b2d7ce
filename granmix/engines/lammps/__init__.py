"""LAMMPS from the PyPI wheel: decks from templates/lammps, granmix's plugin, its log and errors."""
from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from .. import GUARD_TRACE, EngineError, GuardTripped, dies_with_caller, last_thermo  # noqa: F401  (last_thermo: this engine's too)

NAME = "lammps"
FRESH_DECK = "in.lammps"
RESUME_DECK = "resume.lammps"      # continues from `-var checkpoint FILE`
LOG = "log.lammps"
LOGS = "log*.lammps"               # the fresh run's log and every resume's (resume_log)
_HERE = Path(__file__).resolve().parent


def write(scene, outdir) -> dict:
    """Deck, resume deck, initial data and (wet) tables of one simulation (the plugin built
    first when the deck loads it); the particle counts."""
    from . import deck, plugin
    return deck.write(scene, outdir, str(plugin.build()) if deck.needs_plugin(scene.capillary, scene.contact_style)
                      else None)


def inputs(scene) -> list[Path]:
    """The code whose output reaches LAMMPS: the template and its renderer, the shared packing
    and capillary code and, for decks that load it, the plugin's sources."""
    from . import deck
    from .deck import TEMPLATES
    from ... import capillary, contact, packing
    files = sorted(TEMPLATES.glob("*.j2")) + [_HERE / "deck.py"] + [
        Path(m.__file__) for m in (packing, capillary, contact)]
    if deck.needs_plugin(scene.capillary, scene.contact_style):
        src = _HERE / "plugin_src"
        files += sorted(src.glob("*.cpp")) + sorted(src.glob("*.h"))
    return files


def resume_log(k: int) -> str:
    return f"log.resume{k}.lammps"


def unsupported(scene) -> tuple[str, str] | None:
    """(the knob to change, why) when a deck of this scene cannot be written, else None."""
    if scene.contact_style == "hertz_history" and scene.capillary is not None:
        return "contact_style", "only dry cases (its one global damping constant has no bridge; use granmix or granular)"
    if scene.contact_style == "granmix" and scene.capillary == "table":
        return "contact_style", ("granmix/contact computes its bridges itself: use capillary: bridge, or "
                                 "contact_style: granular with the table")
    return None


def build_id(scene: dict) -> str | None:
    """The plugin build a deck loads: the digest of the library file, None for a deck without it."""
    from . import deck, plugin
    if not deck.needs_plugin(scene.get("capillary"), scene.get("contact_style", "granular")):
        return None
    lib = plugin.library_path()
    if not lib.exists():
        return "not built"
    import hashlib
    return "granmix plugin sha256:" + hashlib.sha256(lib.read_bytes()).hexdigest()[:16]


def cost_style(contact_style: str) -> str:
    """The row of the cost model (granmix/cost.py) a run of this contact style is priced by."""
    return contact_style


def drum_wall(scene: dict) -> str:
    """The wall command of the deck (the cost model tells them apart, granmix/cost.py)."""
    return "granmix/drum" if scene.get("contact_style", "granular") == "granmix" else "wall/gran/region"


def kernel(scene: dict) -> str | None:
    """Which generation of granmix/contact's pair loop the deck runs (the cost model prices
    each apart, granmix/cost.py); None for the reference styles."""
    from .plugin import KERNEL
    return KERNEL if scene.get("contact_style", "granular") == "granmix" else None


def checkpoint_unreadable(message: str) -> bool:
    return bool(re.search(r"Last (command|input line): read_restart", message))


def call_completed(log_text: str) -> bool:
    return "Total wall time" in log_text[-500:]


def missing() -> str | None:
    try:
        lmp, _ = paths()
    except ImportError:
        return "the lammps wheel is not installed (make install)"
    return None if lmp.exists() else f"{lmp} is missing: reinstall the lammps wheel (make install)"


def paths() -> tuple[Path, Path]:
    """(real lmp binary, directory holding libmpi.so.12) of the installed wheel."""
    import lammps  # the wheel's package; imported lazily so analysis needs no engine
    pkg = Path(lammps.__file__).resolve().parent
    return pkg / "lmp", Path(sys.prefix) / "lib"


def environment() -> dict:
    _, lib = paths()
    env = dict(os.environ)
    env["LD_LIBRARY_PATH"] = f"{lib}:{env['LD_LIBRARY_PATH']}" if env.get("LD_LIBRARY_PATH") else str(lib)
    env.setdefault("OMP_NUM_THREADS", "1")
    return env


def error_from_log(text: str) -> str | None:
    """The engine's own ERROR line (with the line after it, which names the command)."""
    lines = text.splitlines()
    for k, line in enumerate(lines):
        if line.startswith("ERROR") or " ERROR:" in line or line.startswith("granmix: GUARD"):
            nxt = lines[k + 1].strip() if k + 1 < len(lines) else ""
            return line.strip() + (f" | {nxt}" if nxt.startswith(("Last command", "Last input line")) else "")
    return None


GUARDS = {
    "nonfinite_state": "a position or force is NaN or infinite",
    "kinetic_energy_blowup": "kinetic energy above guards.energy_factor x M g D (value in those units)",
    "overlap_type1": "a type-1 pair overlaps more than guards.max_overlap_fraction (value: overlap / r_min)",
    "overlap_type2": "a type-2 pair overlaps more than guards.max_overlap_fraction (value: overlap / r_min)",
}


def guard_trace(sim_dir: Path, last_step: int) -> dict | None:
    """The overlap guards between frames: the largest measure of each guarded type over every
    check up to last_step (a resume re-runs the steps after its checkpoint: a step counts once,
    its latest line; an abandoned longer continuation's steps are not this run's) and how many
    checks. The measure is (2 r_min - d_min) / r_min of like pairs, a lower bound of their
    real overlap; None when the deck has no overlap guard."""
    path = Path(sim_dir) / GUARD_TRACE
    if not path.exists():
        return None
    names, by_step = [], {}
    for line in path.read_text().splitlines():
        if line.startswith("# TimeStep"):
            names = [n.removeprefix("v_g_overlap") for n in line.split()[2:]]
        elif line and not line.startswith("#"):
            first, *rest = line.split()
            try:
                step, values = int(first), [float(v) for v in rest]
            except ValueError:          # a line a killed call or a full disk cut short
                continue
            if step <= last_step and len(values) == len(names):
                by_step[step] = values
    if not by_step or not names:
        return None
    out = {"checks": len(by_step), "measure": "(2 r_min - d_min) / r_min of like pairs, every check"}
    for k, name in enumerate(names):
        step = max(by_step, key=lambda s: by_step[s][k])
        out[f"overlap_type{name}"] = {"max": max(by_step[step][k], 0.0), "step": step}
    return out


_OVERFLOW = re.compile(r"atom (\d+) has more than (\d+) bridges at step (\d+)")
_HALT = re.compile(r"Fix halt condition for fix-id guard_(\w+) met on step (\d+) with value (\S+)")


def explain(msg: str, log: str = "") -> str:
    """Name the guard that stopped a run, and the step, in words a user can act on."""
    m = _HALT.search(msg)
    if m:
        name, step, value = m.groups()
        return (f"guard {name} tripped at step {step} (value {float(value):.4g}): {GUARDS.get(name, name)}; "
                "the run is numerically unstable (lower timestep_fraction, stiffen, or check the scene)")
    m = _OVERFLOW.search(msg)
    if m:
        atom, slots, step = m.groups()
        return (f"guard bridge_overflow tripped at step {step}: atom {atom} holds more than {slots} bridges, "
                "more than the geometry allows: spheres are being driven into each other (an unstable "
                "timestep?) or max_partners is too small")
    if "Lost atoms" in msg:
        last = last_thermo(log).get("Step")
        after = f" after step {int(last)}" if last is not None else ""
        return (f"guard lost_atoms tripped{after}: {msg.removeprefix('ERROR: ')}; particles left the drum, "
                "usually a timestep too large for the stiffness")
    return msg


def command(deck: str | Path, log_name: str = "log.lammps", ranks: int = 1,
            variables: dict | None = None) -> list[str]:
    lmp, _ = paths()
    cmd = [str(lmp), "-in", str(Path(deck).name), "-log", log_name, "-screen", "none", "-nocite"]
    for k, v in (variables or {}).items():
        cmd += ["-var", str(k), str(v)]
    if ranks > 1 and os.environ.get("SLURM_JOB_ID"):
        # inside a SLURM allocation: its own launcher (the wheel's MPICH speaks PMI2 with it)
        cmd = ["srun", "--mpi=pmi2", "--ntasks", str(ranks), "--cpus-per-task", "1", "--overlap"] + cmd
    elif ranks > 1:
        cmd = [str(Path(sys.prefix) / "bin" / "mpiexec"), "-n", str(ranks)] + cmd
    return cmd


def run(deck: str | Path, workdir: str | Path, log_name: str = "log.lammps",
        ranks: int = 1, label: str = "", variables: dict | None = None) -> float:
    """Run a deck in workdir; returns wall seconds, raises EngineError with LAMMPS' message."""
    workdir = Path(workdir)
    cmd = command(deck, log_name, ranks, variables)
    t0 = time.perf_counter()
    proc = subprocess.run(dies_with_caller(cmd), cwd=workdir, env=environment(), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode < 0:                 # killed: no engine message to show, name the signal
        sig = signal.Signals(-proc.returncode)
        why = {signal.SIGXFSZ: "a file grew past the file-size limit (ulimit -f) or the disk is full",
               signal.SIGKILL: "killed from outside (out of memory, a scheduler, or by hand)"}.get(sig, "")
        raise EngineError(f"LAMMPS {'for ' + label + ' ' if label else ''}was stopped by {sig.name}"
                          f"{': ' + why if why else ''}; rerun to resume from its last checkpoint")
    if proc.returncode != 0:
        log = (workdir / log_name).read_text(errors="replace") if (workdir / log_name).exists() else ""
        msg = error_from_log(log) or error_from_log(proc.stdout + proc.stderr) \
            or (proc.stderr.strip().splitlines() or ["(no message)"])[-1]
        explained = explain(msg, log)
        error = GuardTripped if explained != msg else EngineError     # explain names guards only
        raise error(f"LAMMPS failed{' for ' + label if label else ''} (exit {proc.returncode}): {explained}")
    return wall


def version() -> str:
    import importlib.metadata
    try:
        return importlib.metadata.version("lammps")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"
