"""Build granmix's LAMMPS pair-style plugin against the headers of the installed wheel.

The wheel's LAMMPSConfig.cmake points at a path that does not exist, so the
compiler is called directly: headers from the wheel, mpi.h from the mpich
wheel, linked against the wheel's liblammps.so.0.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SOURCE_DIR = Path(__file__).resolve().parent / "plugin_src"
SOURCES = sorted(SOURCE_DIR.glob("*.cpp"))
HEADERS = sorted(SOURCE_DIR.glob("*.h"))


class PluginBuildError(RuntimeError):
    pass


def library_path() -> Path:
    """Where the built plugin lives: beside the sources, ignored by git."""
    return SOURCE_DIR / "build" / "granmix_bridge.so"


def _wheel_dirs() -> tuple[Path, Path, Path]:
    import lammps
    pkg = Path(lammps.__file__).resolve().parent
    mpi_inc = Path(sys.prefix) / "include"
    return pkg, pkg / "include" / "lammps", mpi_inc


def up_to_date() -> bool:
    lib = library_path()
    if not lib.exists():
        return False
    built = lib.stat().st_mtime
    return all(p.stat().st_mtime <= built for p in SOURCES + HEADERS)


def build(force: bool = False) -> Path:
    """Compile the plugin if missing or stale; atomic, so parallel jobs can call it."""
    lib = library_path()
    if not force and up_to_date():
        return lib
    pkg, inc, mpi_inc = _wheel_dirs()
    if not (mpi_inc / "mpi.h").exists():
        raise PluginBuildError(f"mpi.h not found in {mpi_inc}: install the lammps[mpi] extra (mpich wheel)")
    cxx = os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        raise PluginBuildError("no C++ compiler (g++) on PATH")
    lib.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=lib.parent)
    os.close(fd)
    cmd = [cxx, "-O3", "-fno-semantic-interposition", "-std=c++17", "-fPIC", "-shared", "-DLAMMPS_SMALLBIG", f"-I{inc}", f"-I{mpi_inc}",
           *map(str, SOURCES), "-o", tmp, f"-L{pkg}", "-l:liblammps.so.0", f"-Wl,-rpath,{pkg}"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        raise PluginBuildError("building the LAMMPS plugin failed:\n" + proc.stderr[-4000:])
    os.replace(tmp, lib)
    return lib


if __name__ == "__main__":
    print(build(force="--force" in sys.argv))
