"""This machine's speed against the calibration machines (granmix/machine_speed.py, `granmix probe`)."""
import csv
import json
import platform
import re
import sys
from pathlib import Path

import pytest
import yaml

from granmix import cli, config, machine_speed

ROOT = Path(__file__).resolve().parent.parent
BENCH = ROOT / "docs" / "benchmarks"


def _deck_lines(path: Path) -> list[str]:
    return [line for line in path.read_text().splitlines() if not line.startswith("#")]


def test_the_probe_is_the_deck_its_reference_was_measured_on(tmp_path, raw):
    """The probe's deck and initial packing equal the benchmark's `dry granmix` 4c/4i deck at
    N = 2000 built from the shipped config.yaml (the rows REFERENCE_US is taken from), whatever a
    user's config says: the probe never reads config.yaml."""
    sys.path.insert(0, str(ROOT / "benchmarks"))
    import contact_kernel
    from granmix.engines import lammps
    bench = tmp_path / "bench"
    contact_kernel.prepare(raw, 2000, "dry granmix", machine_speed.PROBE_STEPS, 0.15, bench, ("4c", "4i"), None)
    probe = tmp_path / "probe"
    info = lammps.write(machine_speed.probe_scene(), probe)
    assert info["n_particles"] == 1999
    assert _deck_lines(probe / "in.lammps") == _deck_lines(bench / "in.lammps")
    assert (probe / "data.init").read_bytes() == (bench / "data.init").read_bytes()
    # and the deck and packing the reference holds for: a change to either needs a new reference
    assert machine_speed.deck_digests(probe) == (machine_speed.PROBE_DECK_SHA256, machine_speed.PROBE_DATA_SHA256)


def test_the_reference_is_the_fastest_of_the_calibration_machines_runs_of_that_deck():
    """REFERENCE_US is the mean of the fastest repeats of the benchmark's rows of this deck (same
    N, steps and pair loop), as the probe takes its own."""
    values = []
    for name in machine_speed.REFERENCE_ROWS:
        rows = [r for r in csv.DictReader(open(BENCH / name))
                if (r["pair"], r["N_target"], r["variant"]) == ("4c/4i", "2000", "dry granmix")]
        assert len(rows) == 1, name
        n, steps = int(rows[0]["n_particles"]), int(rows[0]["steps"])
        assert n == 1999 and steps == machine_speed.PROBE_STEPS
        values.append(min(float(s) for s in rows[0]["loop_s_all"].split()) / (n * steps) * 1e6)
    assert machine_speed.REFERENCE_US == pytest.approx(sum(values) / len(values), abs=5e-5)
    from granmix.engines.lammps import plugin
    assert plugin.KERNEL == machine_speed.REFERENCE_KERNEL


def _record(tmp_path, fastest=0.27, **changes) -> Path:
    rec = {"us_per_atom_step": fastest, "us_all": [1.1 * fastest, fastest], "reference_us": 0.18, "factor": 9.9,
           "cpu_share": 0.99, "n_particles": 1999, "steps": 3000, "repeats": 2, "kernel": machine_speed.REFERENCE_KERNEL,
           "platform": platform.platform(), "cpu": machine_speed._cpu_model(), "measured_at": 1798000000.0} | changes
    return machine_speed.save(rec, tmp_path)


def test_a_probe_on_record_sets_the_factor_and_anything_else_prices_at_the_calibration_speed(tmp_path):
    factor, line = machine_speed.load(tmp_path)
    assert factor == 1.0 and "granmix probe" in line
    path = _record(tmp_path, 0.2842)
    factor, line = machine_speed.load(tmp_path)
    # from the fastest repeat over today's reference, not the factor stored with the record
    assert factor == pytest.approx(0.2842 / machine_speed.REFERENCE_US) and "x1.60" in line and str(path) in line
    assert "overstates" not in line
    _record(tmp_path, 0.2842, cpu_share=0.7)
    assert "70% of its core" in machine_speed.load(tmp_path)[1]
    for key, other in (("platform", "Linux-0.0-elsewhere"), ("cpu", "another processor"),
                       ("kernel", "granmix/contact 9")):
        _record(tmp_path, 0.2842, **{key: other})
        factor, line = machine_speed.load(tmp_path)
        assert factor == 1.0 and f"another {key}" in line, key
    for bad in ("{", json.dumps({"us_all": [-1], "measured_at": 0}), json.dumps({"us_all": [float("inf")]}),
                json.dumps({"us_all": [0.3]}), json.dumps({"us_all": [0.3], "measured_at": None})):
        (tmp_path / machine_speed.FILE).write_text(bad)
        factor, line = machine_speed.load(tmp_path)
        assert factor == 1.0 and "damaged" in line, bad


def _total(out: str) -> float:
    return float(re.search(r"^total (\d+) core-minutes", out, re.M).group(1))


def test_estimate_prices_every_run_at_the_probed_speed(tmp_path, capsys):
    assert cli.main(["estimate", "--fidelity", "default", "--results", str(tmp_path)]) == 0
    plain = capsys.readouterr().out
    _record(tmp_path, 2 * machine_speed.REFERENCE_US)
    assert cli.main(["estimate", "--fidelity", "default", "--results", str(tmp_path), "--csv",
                     str(tmp_path / "rows.csv")]) == 0
    probed = capsys.readouterr().out
    assert "calibration machines' speed" in plain and "x2.00 the calibration machines'" in probed
    assert _total(probed) == pytest.approx(2 * _total(plain), abs=1)
    rows = {r["sim"]: r for r in csv.DictReader(open(tmp_path / "rows.csv"))}
    row_4c = next(line for line in plain.splitlines() if line.split()[:1] == ["4c"])
    assert float(rows["4c"]["estimated_core_min"]) == pytest.approx(2 * float(row_4c.split()[6]), abs=0.11)
    assert {float(r["machine_factor"]) for r in rows.values()} == {2.0}
    # an unresolved case's resolving cost too
    resolving = [re.search(r"~(\d+) core-min", line).group(1) for out in (plain, probed)
                 for line in out.splitlines() if line.split()[:1] == ["4d"]]
    assert int(resolving[1]) == pytest.approx(2 * int(resolving[0]), abs=1)
    # the runs lengthened to the cap
    at_most = [float(re.search(r"at most (\d+) core-minutes", out).group(1)) for out in (plain, probed)]
    assert at_most[1] == pytest.approx(2 * at_most[0], abs=1)
    # the per-atom-step figures are the calibration machines'
    assert "us per atom-step dry" in probed and "on the calibration machines" in probed


def test_a_studys_estimate_is_priced_at_the_probed_speed_and_a_clusters_is_not(raw, tmp_path, capsys):
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(raw))
    rows = {}
    for label in ("plain", "probed"):
        if label == "probed":
            _record(tmp_path, 2 * machine_speed.REFERENCE_US)
        out = tmp_path / f"{label}.csv"
        assert cli.main(["estimate", "--config", str(path), "--study", "switches", "--results", str(tmp_path),
                         "--csv", str(out)]) == 0
        rows[label] = list(csv.DictReader(open(out)))
    assert [float(r["estimated_s"]) for r in rows["probed"]] == pytest.approx(
        [2 * float(r["estimated_s"]) for r in rows["plain"]], rel=1e-4)
    assert "x2.00 the calibration machines'" in capsys.readouterr().out
    assert cli.main(["estimate", "--config", str(path), "--fidelity", "cluster", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "calibration machines' speed: runs of 16 ranks are for a cluster" in out and "x2.00" not in out


def test_a_probe_beside_other_work_says_its_factor_overstates():
    rec = {"us_per_atom_step": 0.3, "us_all": [0.3, 0.31], "reference_us": 0.18, "factor": 1.67,
           "cpu_share": 0.7, "n_particles": 1999, "steps": 3000, "repeats": 2}
    assert "WARNING" in machine_speed.describe(rec) and "70%" in machine_speed.describe(rec)
    assert "WARNING" not in machine_speed.describe(rec | {"cpu_share": 0.99})


def test_probe_refuses_no_repeats(capsys):
    assert cli.main(["probe", "--repeats", "0"]) == 2
    assert "at least 1" in capsys.readouterr().err


@pytest.mark.engine
def test_probe_times_the_deck_here_and_estimate_reads_it(tmp_path, capsys):
    assert cli.main(["probe", "--repeats", "1", "--results", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    rec = json.loads((tmp_path / machine_speed.FILE).read_text())
    assert rec["n_particles"] == 1999 and rec["steps"] == machine_speed.PROBE_STEPS and rec["repeats"] == 1
    assert rec["factor"] == pytest.approx(min(rec["us_all"]) / machine_speed.REFERENCE_US, rel=2e-3)
    assert rec["us_per_atom_step"] == min(rec["us_all"]) and rec["kernel"] == machine_speed.REFERENCE_KERNEL
    assert 0 < rec["cpu_share"] <= 1.01 and f"x{rec['factor']:.2f}" in out
    assert cli.main(["estimate", "--fidelity", "smoke", "--results", str(tmp_path)]) == 0
    assert f"x{rec['factor']:.2f} the calibration machines'" in capsys.readouterr().out
