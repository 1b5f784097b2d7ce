"""The workflow as a user drives it: config routes, settings that must rerun outputs, profiles
that must not touch each other, a config edited mid-run, and a SIGKILLed snakemake."""
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from conftest import ROOT

pytestmark = pytest.mark.engine


def workdir(dst: Path, raw: dict) -> Path:
    for item in ("Snakefile", "rules", "profiles"):
        src = ROOT / item
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst / item)
    (dst / "config.yaml").write_text(yaml.safe_dump(raw, sort_keys=False))
    return dst


def smk(cwd: Path, *args, check=True, env=None) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, capture_output=True, text=True,
                          env=env)
    if check:
        assert proc.returncode == 0, (proc.stdout + proc.stderr)[-3000:]
    return proc


def planned(proc) -> dict[str, int]:
    import re
    out = proc.stdout + proc.stderr
    if "Job stats:" not in out:
        return {}
    stats = out.split("Job stats:")[1]
    return {m[0]: int(m[1]) for m in re.findall(r"^(\w+)\s+(\d+)\s*$", stats, re.M) if m[0] != "total"}


@pytest.fixture
def raw_smoke(raw):
    raw["fidelity"] = "smoke"
    raw["profiles"]["smoke2"] = dict(raw["profiles"]["smoke"], seed=2)
    return raw


def test_configfile_is_honoured_and_typos_are_refused(tmp_path, raw):
    wd = workdir(tmp_path, raw)                                   # config.yaml says fidelity: default
    (wd / "alt.yaml").write_text("fidelity: smoke\n")
    proc = smk(wd, "-n", "results/4h/is.json", "--configfile", "alt.yaml")
    assert "results/sims/smoke/lammps/4h/data.init" in proc.stdout + proc.stderr
    proc = smk(wd, "-n", "results/4h/is.json", "--config", "fidelty=smoke", check=False)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0 and "Job stats" not in out
    line = [ln for ln in out.splitlines() if "fidelty" in ln]
    assert line and "unknown key" in line[0], out[-2000:]
    # a duplicated key in the file Snakemake is pointed to is refused too
    (wd / "dup.yaml").write_text("fidelity: smoke\nfidelity: default\n")
    proc = smk(wd, "-n", "results/4h/is.json", "--configfile", "dup.yaml", check=False)
    assert proc.returncode != 0 and "duplicate key" in proc.stdout + proc.stderr


def test_injected_name_never_runs(tmp_path, raw_smoke):
    marker = tmp_path / "INJECTED"
    raw_smoke["profiles"][f"x\nshell touch {marker}"] = raw_smoke["profiles"]["smoke"]
    raw_smoke["fidelity"] = f"x\nshell touch {marker}"
    wd = workdir(tmp_path, raw_smoke)
    proc = smk(wd, "-j1", "results/4h/is.json", check=False)
    assert proc.returncode != 0 and "Job stats" not in proc.stdout + proc.stderr
    assert not marker.exists()


def test_settings_rerun_outputs_profiles_keep_theirs_config_edits_do_not_leak(tmp_path, raw_smoke):
    wd = workdir(tmp_path, raw_smoke)
    cfg_file = wd / "config.yaml"
    # 1. a config edit while the workflow runs reaches none of its jobs
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "-j1", "results/4h/check.json"], cwd=wd,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log = wd / "results/sims/smoke/lammps/4b/log.lammps"
    t0 = time.time()
    while not log.exists() and time.time() - t0 < 120:
        time.sleep(0.05)
    edited = json.loads(json.dumps(raw_smoke))
    edited["analysis"]["radial_bins"] = 5
    cfg_file.write_text(yaml.safe_dump(edited, sort_keys=False))
    out, _ = proc.communicate(timeout=600)
    assert proc.returncode == 0, out[-3000:]
    for case in ("4b", "4h"):
        assert json.loads((wd / f"results/{case}/is.json").read_text())["grid"]["radial_bins"] == 6
    # 2. the edit, now in force, reruns the analysis, not the simulations
    plan = planned(smk(wd, "-n", "results/4h/check.json"))
    assert plan.get("measure") == 2 and "simulate" not in plan and "prepare" not in plan, plan
    smk(wd, "-j2", "results/4h/check.json")
    assert json.loads((wd / "results/4h/is.json").read_text())["grid"]["radial_bins"] == 5
    # 3. another profile runs beside this one and leaves its results alone
    smoke_run = (wd / "results/sims/smoke/lammps/4h/run.json").read_text()
    smk(wd, "-j2", "results/4h/is.json", "--config", "fidelity=smoke2")
    assert json.loads((wd / "results/4h/is.json").read_text())["profile"] == "smoke2"
    assert (wd / "results/sims/smoke/lammps/4h/run.json").read_text() == smoke_run
    plan = planned(smk(wd, "-n", "results/4h/is.json"))             # back to smoke: only the view
    assert "simulate" not in plan and "prepare" not in plan and plan.get("case_is") == 1, plan
    # status reports the configured profile and the view's profile
    st = subprocess.run([sys.executable, "-m", "granmix", "status", "--config", "config.yaml"], cwd=wd,
                        capture_output=True, text=True)
    assert st.returncode == 0 and st.stdout.startswith("profile smoke\n"), st.stdout + st.stderr
    assert [ln for ln in st.stdout.splitlines() if ln.startswith("4h")][0].split()[2] != "done"


def test_sigkilled_snakemake_resumes_with_make_all_s_commands(tmp_path, raw_smoke):
    raw_smoke["guards"]["checkpoints_per_revolution"] = 8
    wd = workdir(tmp_path, raw_smoke)
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "-j1", "results/4i/is.json"], cwd=wd,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    ck = wd / "results/sims/smoke/lammps/4i/checkpoint.b"
    t0 = time.time()
    while not ck.exists() and time.time() - t0 < 300:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    assert ck.exists() and not (wd / "results/sims/smoke/lammps/4i/run.json").exists()
    # plain snakemake names the lock; `granmix unlock` (what `make all` runs first) clears a stale one
    proc2 = smk(wd, "-j1", "results/4i/is.json", check=False)
    assert proc2.returncode != 0 and "unlock" in (proc2.stdout + proc2.stderr).lower()
    un = subprocess.run([sys.executable, "-m", "granmix", "unlock"], cwd=wd, capture_output=True, text=True)
    assert un.returncode == 0 and "stale" in un.stdout, un.stdout + un.stderr
    smk(wd, "-j1", "results/4i/is.json")      # profiles/default: rerun-incomplete, resumes
    run = json.loads((wd / "results/sims/smoke/lammps/4i/run.json").read_text())
    assert run["resumed"], run
    assert json.loads((wd / "results/4i/is.json").read_text())["IS_radial"]["mean"] is not None


def test_raising_revolutions_in_the_config_continues_the_runs(tmp_path, raw_smoke):
    """A user who raises `revolutions` and reruns snakemake gets the longer run by continuing
    the finished one: prepare and simulate rerun, the engine runs once more from final.restart."""
    raw_smoke["profiles"]["smoke"]["revolutions"] = 0.25
    wd = workdir(tmp_path, raw_smoke)
    smk(wd, "-j1", "results/4c/is.json")
    sim = wd / "results" / "sims" / "smoke" / "lammps" / "4c"
    short = json.loads((sim / "run.json").read_text())
    (wd / "longer.yaml").write_text("profiles:\n  smoke:\n    revolutions: 0.5\n")
    proc = smk(wd, "-j1", "results/4c/is.json", "--configfile", "longer.yaml")
    assert planned(proc).get("simulate") == 1 and planned(proc).get("prepare") == 1
    run = json.loads((sim / "run.json").read_text())
    assert [a["deck"] for a in run["engine_calls"]] == ["in.lammps", "resume.lammps"]
    assert run["engine_calls"][1]["checkpoint"] == "final.restart"
    assert run["continued"][0]["from_revolutions"] == pytest.approx(short["revolutions"])
    scene = json.loads((sim / "scene.json").read_text())
    assert run["revolutions"] == scene["revolutions"] > short["revolutions"] + 0.2   # whole dumps: 0.29 -> 0.54
    is_json = json.loads((wd / "results" / "4c" / "is.json").read_text())
    assert is_json["replicates"][0]["revolutions"] == pytest.approx(run["revolutions"])
