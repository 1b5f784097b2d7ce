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
# the generation of granmix/contact's pair loop, recorded in run.json: a change that changes what
# an atom-step costs gets a new name, and the cost model (granmix/cost.py) prices it apart
# 1: one pass over the list, periodic pairs from both sides (stops 11-15);
# 2: periodic pairs once, a branch-free pass picks the touching entries, built for the host CPU;
# 3: each list entry holds its contact history between neighbour-list builds (the atoms' slots
#    only across builds), so the loop no longer writes the partner's slot every step; positions
#    and radii in one row per atom; wet, each entry's radius-only bridge factors per build;
# 4: the branch-free pass sorts touching entries from held ones that are apart, and the contact
#    law and the stretched-bridge law run in separate loops (no per-entry touching branch)
KERNEL = "granmix/contact 4"
SOURCES = sorted(SOURCE_DIR.glob("*.cpp"))
HEADERS = sorted(SOURCE_DIR.glob("*.h"))


class PluginBuildError(RuntimeError):
    pass


def library_path() -> Path:
    """Where the built plugin lives: beside the sources, ignored by git."""
    return SOURCE_DIR / "build" / "granmix_bridge.so"


def arch_flags() -> list[str]:
    """Code generation for the CPU that builds the plugin: wide vectors, about 10 % off the pair
    loop on this machine (docs/benchmarks/contact_kernel.md). Multiply-adds are not fused
    (-ffp-contract=off), so every build rounds as the portable one does and a native build
    gives the same numbers to the last bit as any other, and as its reference styles' tests
    expect; fusing would buy about 6 % more. A cluster whose compute nodes are older than the
    node that builds sets GRANMIX_PLUGIN_MARCH to their common level (e.g. x86-64-v3);
    "none" leaves the compiler's default."""
    march = os.environ.get("GRANMIX_PLUGIN_MARCH", "native").strip()
    return ["-ffp-contract=off"] + ([] if march in ("", "none") else [f"-march={march}"])


def _flags_path() -> Path:
    return library_path().with_suffix(".flags")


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
    flags = _flags_path()
    if not flags.exists() or flags.read_text().split() != arch_flags():
        return False                 # built for another CPU level: build again
    return all(p.stat().st_mtime <= built for p in SOURCES + HEADERS)


def compile_sources(sources: list[Path], out: Path, arch: list[str]) -> Path:
    """Compile plugin sources into `out`, written to a temporary file and renamed into place,
    so a parallel job never loads half a library. arch: the code-generation flags."""
    pkg, inc, mpi_inc = _wheel_dirs()
    if not (mpi_inc / "mpi.h").exists():
        raise PluginBuildError(f"mpi.h not found in {mpi_inc}: install the lammps[mpi] extra (mpich wheel)")
    cxx = os.environ.get("CXX") or shutil.which("g++") or shutil.which("c++")
    if cxx is None:
        raise PluginBuildError("no C++ compiler (g++) on PATH")
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".so", dir=out.parent)
    os.close(fd)
    cmd = [cxx, "-O3", *arch, "-fno-semantic-interposition", "-std=c++17", "-fPIC", "-shared", "-DLAMMPS_SMALLBIG",
           f"-I{inc}", f"-I{mpi_inc}", *map(str, sources), "-o", tmp, f"-L{pkg}", "-l:liblammps.so.0",
           f"-Wl,-rpath,{pkg}"]
    proc = subprocess.run(cmd, capture_output=True, text=True)
    if proc.returncode != 0:
        os.unlink(tmp)
        raise PluginBuildError("building the LAMMPS plugin failed:\n" + proc.stderr[-4000:])
    os.replace(tmp, out)
    return out


def build(force: bool = False) -> Path:
    """Compile the plugin if missing or stale; atomic, so parallel jobs can call it."""
    lib = library_path()
    if not force and up_to_date():
        return lib
    compile_sources(SOURCES, lib, arch_flags())
    _flags_path().write_text(" ".join(arch_flags()) + "\n")
    return lib


if __name__ == "__main__":
    print(build(force="--force" in sys.argv))
