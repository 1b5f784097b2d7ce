"""The engines granmix drives, behind one interface; the rest of granmix names none of them.

An engine is a module `granmix.engines.<name>` that provides:

    NAME, FRESH_DECK, RESUME_DECK (None: a killed run starts over), LOG
    write(scene, outdir) -> counts      deck files, initial data, tables of one simulation
    inputs(scene) -> [Path]             the code whose output reaches the engine (the digest)
    run(deck, workdir, log_name, ranks, label, variables) -> wall seconds, or EngineError
    checkpoint_unreadable(message)      the resume failed because its checkpoint was unreadable
    call_completed(log_text)            the log shows an engine call that ran to its end
    last_thermo(log_text) -> dict       the last thermo row (status, run.json)
    error_from_log(log_text)            the engine's own error line, or None
    version() -> str                    which build ran (run.json, the digest)
    build_id(scene) -> str | None       granmix's own compiled part the deck loads (provenance)
    unsupported(scene)                  (knob, why) for what the engine cannot run, else None
    cost_style(contact_style)           the cost model's row (granmix/cost.py) for its runs
    drum_wall(scene)                    the drum wall the deck uses (the cost model tells them apart)
    missing() -> str | None             why the engine cannot run on this machine
"""
from __future__ import annotations

import importlib
from types import ModuleType

NAMES = ("lammps", "liggghts")
DEFAULT = "lammps"          # a profile that names no engine


class EngineError(RuntimeError):
    """An engine call failed; the message carries the engine's own words."""


class GuardTripped(EngineError):
    """A guard stopped the run: the scene is numerically inadmissible, the engine itself is fine."""


def get(name: str) -> ModuleType:
    if name not in NAMES:
        raise ValueError(f"engine {name!r}: granmix drives {' and '.join(NAMES)}")
    return importlib.import_module(f"{__name__}.{name}")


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
