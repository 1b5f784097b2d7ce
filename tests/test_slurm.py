"""The cluster route on a real SLURM: a 2-rank simulation submitted through profiles/slurm to
the one-node cluster of cluster/slurm-up.sh (Debian's slurm-wlm with accounting), launched by
srun. Skipped with the reason where SLURM cannot start (not root, no apt-get, no executor plugin)."""
import json
import shutil
import subprocess
import sys

import pytest

from conftest import ROOT


@pytest.fixture(scope="module")
def slurm():
    try:
        import snakemake_executor_plugin_slurm  # noqa: F401
    except ImportError:
        pytest.skip("the SLURM executor plugin is not installed (pip install -e '.[cluster]')")
    up = subprocess.run(["bash", str(ROOT / "cluster" / "slurm-up.sh")], capture_output=True, text=True, timeout=1200)
    if up.returncode != 0:
        pytest.skip(f"SLURM could not start: {(up.stdout + up.stderr).strip().splitlines()[-1:]}")


@pytest.mark.engine
def test_a_two_rank_simulation_runs_through_the_slurm_profile(slurm, tmp_path):
    for item in ("Snakefile", "rules", "profiles", "config.yaml"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / item)
    (tmp_path / "two_ranks.yaml").write_text("profiles:\n  smoke:\n    mpi_ranks: 2\n")
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--profile", "profiles/slurm", "results/4c/is.json",
                           "--config", "fidelity=smoke", "--configfile", "two_ranks.yaml"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    out = proc.stdout + proc.stderr
    job = int(out.split("with SLURM jobid ")[1].split()[0])
    sim = tmp_path / "results" / "sims" / "smoke" / "lammps" / "4c"
    run = json.loads((sim / "run.json").read_text())
    assert run["mpi_ranks"] == 2 and "Loop time of" in (sim / "log.lammps").read_text()
    assert " on 2 procs for " in (sim / "log.lammps").read_text()
    # the accounting: the job, and its engine step of 2 tasks launched by srun
    acct = subprocess.run(["sacct", "-j", str(job), "--parsable2", "--noheader", "--format=JobID,JobName,State,NTasks"],
                          capture_output=True, text=True, check=True).stdout.splitlines()
    steps = [ln.split("|") for ln in acct]
    assert steps[0][2] == "COMPLETED"
    assert any(s[1] == "lmp" and s[2] == "COMPLETED" and s[3] == "2" for s in steps), acct
