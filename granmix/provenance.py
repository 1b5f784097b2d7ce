"""Where a number came from: the code (git commit, and whether the tree had changes), the
engine build, the profile and the digest of the settings. Every run.json, is.json and the
report carry it, so a result can be traced to what made it."""
from __future__ import annotations

import functools
import platform
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


@functools.cache
def code_state() -> dict:
    """The checkout's commit and whether tracked files differ from it; 'unknown' outside git."""
    def git(*args):
        return subprocess.run(["git", "-C", str(ROOT), *args], capture_output=True, text=True, timeout=30)
    try:
        head = git("rev-parse", "HEAD")
        if head.returncode != 0:
            return {"commit": "unknown", "dirty": None}
        dirty = git("status", "--porcelain", "--untracked-files=no")
        return {"commit": head.stdout.strip(), "dirty": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": "unknown", "dirty": None}


def block(engine, scene: dict) -> dict:
    """The provenance of one simulation's outputs (engine: its granmix.engines module)."""
    return {"granmix_commit": code_state()["commit"], "granmix_dirty": code_state()["dirty"],
            "engine": engine.NAME, "engine_version": engine.version(), "engine_build": engine.build_id(scene),
            "profile": scene.get("profile"), "deck_digest": scene.get("digest"),
            "python": sys.version.split()[0], "platform": platform.platform()}
