"""The engines granmix drives, behind one interface; the rest of granmix names none of them.

An engine is a module `granmix.engines.<name>` that provides:

    NAME, FRESH_DECK, RESUME_DECK (None: a killed run starts over), LOG
    write(scene, outdir) -> counts      deck files, initial data, tables of one simulation
    inputs(scene) -> [Path]             the code whose output reaches the engine (the digest)
    run(deck, workdir, log_name, ranks, label, variables) -> wall seconds, or EngineError
    checkpoint_unreadable(message)      the resume failed because its checkpoint was unreadable
    call_completed(log_text)            the log shows an engine call that ran to its end
    last_thermo(log_text) -> dict       the last thermo row (status, run.json)
    (engines.loop_cpu(log_text): the run loops' wall and CPU core-seconds, from a LAMMPS log)
    error_from_log(log_text)            the engine's own error line, or None
    version() -> str                    which build ran (run.json, the digest)
    build_id(scene) -> str | None       granmix's own compiled part the deck loads (provenance)
    unsupported(scene)                  (knob, why) for what the engine cannot run, else None
    cost_style(contact_style)           the cost model's row (granmix/cost.py) for its runs
    drum_wall(scene)                    the drum wall the deck uses (the cost model tells them apart)
    kernel(scene) -> str | None         granmix's pair loop generation the deck runs (cost model)
    missing() -> str | None             why the engine cannot run on this machine
"""
from __future__ import annotations

import importlib
import re
from pathlib import Path
from types import ModuleType

NAMES = ("lammps", "liggghts")
DEFAULT = "lammps"          # a profile that names no engine
GUARD_TRACE = "guard_trace.txt"   # run state: a deck's in-run guard checks, if it has any (guard_trace)


class EngineError(RuntimeError):
    """An engine call failed; the message carries the engine's own words."""


class GuardTripped(EngineError):
    """A guard stopped the run: the scene is numerically inadmissible, the engine itself is fine."""


class DeckError(ValueError):
    """A value that must not reach a deck (it would end the line it sits in)."""


def dies_with_caller(cmd: list[str]) -> list[str]:
    """An engine command that gets SIGTERM when the thread that started it ends (Linux
    PR_SET_PDEATHSIG, set by util-linux' setpriv before it execs the engine). The workflow's
    jobs are threads of the one Snakemake process, so an engine would otherwise outlive a
    killed Snakemake and, after `unlock`, run beside its own rerun on the same checkpoints.
    Not preexec_fn: that is unsafe in a process with threads. Without setpriv: the command."""
    import shutil
    setpriv = shutil.which("setpriv")
    return [setpriv, "--pdeathsig", "TERM", "--", *cmd] if setpriv else list(cmd)


def _one_line(value):
    """Every value rendered into a deck stays on its line: a newline would start a new command
    (e.g. `shell ...`). Config validation refuses such names first; this is the second wall."""
    text = "" if value is None else str(value)
    if "\n" in text or "\r" in text or "\x00" in text:
        raise DeckError(f"refusing to render {text!r} into a deck: it contains a line break")
    return value


def templates_dir() -> Path:
    """The deck templates, one folder per engine: granmix/templates/ in an installed wheel
    (pyproject.toml maps the checkout's templates/ there), the checkout's root templates/ when
    granmix runs from a clone (PYTHONPATH or an editable install)."""
    package = Path(__file__).resolve().parent.parent
    for folder in (package / "templates", package.parent / "templates"):
        if folder.is_dir():
            return folder
    raise FileNotFoundError(f"granmix's deck templates are neither in {package / 'templates'} (an installed "
                            f"wheel) nor in {package.parent / 'templates'} (a checkout): reinstall granmix")


def template_env(folder: Path):
    """The Jinja environment of an engine's deck templates: strict, one value per line."""
    import jinja2
    return jinja2.Environment(loader=jinja2.FileSystemLoader(folder), undefined=jinja2.StrictUndefined,
                              trim_blocks=True, lstrip_blocks=True, keep_trailing_newline=True,
                              finalize=_one_line)


def get(name: str) -> ModuleType:
    if name not in NAMES:
        raise ValueError(f"engine {name!r}: granmix drives {' and '.join(NAMES)}")
    return importlib.import_module(f"{__name__}.{name}")


_LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs", re.M)
_CPU_USE = re.compile(r"^([0-9.]+)% CPU use with (\d+) MPI tasks", re.M)


def last_loop_s(log: str) -> float:
    """Wall seconds of the last run loop of a LAMMPS-family log (a deck's timed, turning run)."""
    loops = _LOOP.findall(log)
    if not loops:
        raise ValueError("the log has no finished run loop")
    return float(loops[-1][0])


def loop_cpu(log: str) -> tuple[float, float] | None:
    """(wall core-seconds, CPU core-seconds) of every run loop of a LAMMPS log: each loop's time
    times its cores ("on N procs": ranks x threads), and what LAMMPS itself reports after it
    ("X% CPU use with P MPI tasks": each rank's CPU time, all its threads, over the loop's
    time), i.e. time x P x X / 100. Their ratio says whether the engine had its cores: on a
    machine with more busy processes than cores a run takes longer than it costs, and its wall
    time is then no measure of its cost (granmix/cost.py). None when a loop has no such line
    (LIGGGHTS 3.8 prints none; LAMMPS none for `run ... post no`) or the log no loop."""
    loops, uses = list(_LOOP.finditer(log)), list(_CPU_USE.finditer(log))
    if not loops:
        return None
    wall = cpu = 0.0
    for k, loop in enumerate(loops):
        end = loops[k + 1].start() if k + 1 < len(loops) else len(log)
        use = next((u for u in uses if loop.end() <= u.start() < end), None)
        if use is None:
            return None
        seconds = float(loop.group(1))
        wall += seconds * int(loop.group(2))
        cpu += seconds * int(use.group(2)) * float(use.group(1)) / 100.0
    return wall, cpu


def last_thermo(log: str) -> dict:
    """The last thermo row of the last run of a LAMMPS-family log (LAMMPS, LIGGGHTS), keyed by
    the thermo header."""
    header, last = None, None
    for line in log.splitlines():
        words = line.split()
        if words[:1] == ["Step"]:
            header, last = words, None
        elif header and len(words) == len(header):
            try:
                last = [float(w) for w in words]
            except ValueError:
                continue
    return dict(zip(header, last)) if header and last else {}
