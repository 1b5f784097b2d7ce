"""Snakemake's working-directory lock after a killed run.

A SIGKILLed snakemake leaves .snakemake/locks/ behind and the next invocation stops with a
LockException. When no snakemake process is alive in this folder the lock is stale: removing
it (what `snakemake --unlock` does) is then safe, and `make all` does it before it runs.
"""
from __future__ import annotations

import os
from pathlib import Path


def lock_files(workdir: Path) -> list[Path]:
    return sorted((Path(workdir) / ".snakemake" / "locks").glob("*.lock"))


def live_snakemake(workdir: Path) -> list[int]:
    """PIDs of snakemake processes working in workdir (Linux /proc), not counting this one."""
    workdir = Path(workdir).resolve()
    mine = {os.getpid(), os.getppid()}
    pids = []
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit() or int(proc.name) in mine:
            continue
        try:
            cmd = (proc / "cmdline").read_bytes().split(b"\0")
            cwd = Path(os.readlink(proc / "cwd"))
        except OSError:
            continue
        if cwd == workdir and any(b"snakemake" in part for part in cmd[:3]):
            pids.append(int(proc.name))
    return pids


def unlock_if_stale(workdir: Path = Path(".")) -> str:
    """Remove a lock that no live process holds; returns what was done, in one line."""
    locks = lock_files(workdir)
    if not locks:
        return "no snakemake lock"
    live = live_snakemake(workdir)
    if live:
        return f"snakemake lock kept: snakemake is running here (pid {', '.join(map(str, live))})"
    for lock in locks:                  # what `snakemake --unlock` removes
        lock.unlink(missing_ok=True)
    return f"removed a stale snakemake lock ({len(locks)} lock files of a killed run)"
