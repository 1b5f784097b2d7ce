import copy
import gzip
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from granmix import config

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def raw_config() -> dict:
    return yaml.load((ROOT / "config.yaml").read_text(), Loader=config._Loader)


@pytest.fixture(autouse=True)
def calibration_speed(monkeypatch, tmp_path_factory):
    """`estimate` in a test prices at the calibration machines' speed whatever probe this
    checkout's results/ holds (`granmix probe`): its figures are the tests' closed forms. A test
    that names its own --results tree gets that tree's record."""
    from granmix import machine_speed
    real = machine_speed.load
    nowhere = tmp_path_factory.getbasetemp() / "no-probe-here"
    checkouts = {(ROOT / "results").resolve(), (Path.cwd() / "results").resolve()}
    monkeypatch.setattr(machine_speed, "load",
                        lambda results: real(nowhere if Path(results).resolve() in checkouts else results))


@pytest.fixture
def raw(raw_config) -> dict:
    """A fresh, mutable copy of the shipped config.yaml."""
    return copy.deepcopy(raw_config)


def workflow_copy(dst: Path, *extra) -> None:
    """Snakefile, rules, profiles and report captions (plus `extra`) in a scratch directory;
    granmix itself stays installed."""
    import shutil
    for item in ("Snakefile", "rules", "profiles", "report", *extra):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst / item)


@pytest.fixture(scope="session")
def smoke_all(tmp_path_factory) -> Path:
    """One finished `snakemake -j2 all` under the smoke profile in a scratch copy of the workflow,
    shared by the tests that read its outputs (one smoke `all` per test session)."""
    wd = tmp_path_factory.mktemp("smoke_all")
    workflow_copy(wd, "config.yaml")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "-j2", "all", "--config", "fidelity=smoke",
                           "--quiet", "rules"], cwd=wd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return wd


def dump_text(sim_dir: Path) -> str:
    """The text of a finished run's frames (dump.txt.gz, decompressed)."""
    from granmix import pipeline
    with gzip.open(Path(sim_dir) / pipeline.DUMP, "rt") as fh:
        return fh.read()


def sphere_deck_head(boundary: str) -> str:
    """First lines of every granular test deck: SI units, spheres, newton off, ghost velocities."""
    return f"""units si
atom_style sphere
atom_modify map array
boundary {boundary}
newton off
comm_modify vel yes
"""


def two_body_box(ntypes: int) -> str:
    """Head of a LAMMPS deck for a few spheres in a closed 2 cm box, SI units, newton off."""
    return sphere_deck_head("f f f") + f"""region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box {ntypes} box
"""


# a child process runs simulate exactly as the simulate rule does; it is killed from outside
CHILD = """
import os, signal, sys
from granmix import pipeline
if sys.argv[2] == "after_dump_rename":      # die right after dump.txt.gz is in place, before run.json
    real = pipeline.write_json
    def write_json(path, obj):
        if str(path).endswith("run.json"):
            os.kill(os.getpid(), signal.SIGKILL)
        real(path, obj)
    pipeline.write_json = write_json
if sys.argv[2] == "after_run_json":         # die after run.json, before the run state is cleared
    real_discard = pipeline._discard_checkpoints
    def discard(d):
        if (pipeline.Path(d) / "run.json").exists():
            os.kill(os.getpid(), signal.SIGKILL)
        real_discard(d)
    pipeline._discard_checkpoints = discard
pipeline.simulate(sys.argv[1], "child", int(sys.argv[3]) or None)
"""


def run_and_kill(d: Path, when, timeout=120.0, ranks: int = 0) -> int:
    """Start simulate in its own process group (as the simulate rule runs it) and SIGKILL the
    whole group at `when`: "settling", "mid_run" (two checkpoints), a number of checkpoints
    written, or "after_dump_rename" / "after_run_json" (the child kills itself there).
    Returns the number of distinct checkpoint writes seen."""
    proc = subprocess.Popen([sys.executable, "-c", CHILD, str(d), str(when), str(ranks)], start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    part = d / "frames.part"

    seen = set()
    first_seen = {}                      # (file, mtime, size) -> when this state was first seen
    written = set()

    def reached() -> bool:
        now = time.time()
        for c in ("checkpoint.a", "checkpoint.b"):
            if (d / c).exists():
                st = (d / c).stat()
                seen.add((c, st.st_mtime_ns))
                # a write counts once the file has stayed as it is for 50 ms: the engine creates
                # it before writing it, and a kill in between leaves a file no restart can read
                # (the resume then rightly falls back to an older state)
                since = first_seen.setdefault((c, st.st_mtime_ns, st.st_size), now)
                if st.st_size > 0 and now - since >= 0.05:
                    written.add((c, st.st_mtime_ns))
        if isinstance(when, int):
            return len(written) >= when
        if when == "settling":           # thermo runs, rotation (and its frames) not yet started
            log = d / "log.lammps"
            return log.exists() and "Step" in log.read_text(errors="replace") and not part.exists()
        if when == "mid_run":            # two checkpoints written, more frames to come
            return (d / "checkpoint.b").exists() and part.exists()
        return False

    while proc.poll() is None:
        if reached():
            os.killpg(proc.pid, signal.SIGKILL)
            break
        if time.time() - t0 > timeout:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError(f"{when} never reached")
        time.sleep(0.005)
    proc.wait()
    assert proc.returncode == -signal.SIGKILL, (when, proc.returncode, proc.stderr.read()[-2000:])
    return len(seen)
