"""granmix report: summary.csv and report.html again from a committed tree of kept JSON."""
import csv
import json
import shutil
from pathlib import Path

import pytest

from granmix import cli, config

ROOT = Path(__file__).resolve().parents[1]
KEPT = ROOT / "docs" / "results" / "default"


def _copy(tmp_path) -> Path:
    dst = tmp_path / "default"
    shutil.copytree(KEPT, dst, ignore=shutil.ignore_patterns("summary.csv", "report.html", "figures"))
    return dst


def test_report_rebuilds_the_summary_from_kept_json_without_dumps(tmp_path, capsys):
    dst = _copy(tmp_path)
    args = ["report", "--results", str(dst), "--fidelity", "default", "--config", str(ROOT / "config.yaml")]
    assert cli.main(args) == 0
    cfg = config.load(ROOT / "config.yaml", "default")
    rows = list(csv.DictReader((dst / "summary.csv").open()))
    assert [r["case"] for r in rows] == list(cfg.cases)
    for r in rows:
        if cfg.cases[r["case"]].wet:          # every verdict is the kept check.json's, none recomputed
            ck = json.loads((dst / r["case"] / "check.json").read_text())
            assert r["verdict"] == ck["verdict"]
            if ck["verdict"] == "not_stationary":     # no verdict: the change beside it, marked unjudged
                assert r["change_pct"] == "" and float(r["unjudged_change_pct"]) == pytest.approx(
                    ck["all_measures"][cfg.analysis.verdict_measure]["change_pct"], rel=1e-5)
    html = (dst / "report.html").read_text()
    summary, prov = html.split("<h2>Provenance</h2>")
    assert summary.count("<tr>") == len(cfg.cases) + 1 and "data:image/png;base64," in html
    # runs kept before run.json carried provenance: one row of unknowns naming every case
    assert "<td>?</td>" in prov and " ".join(cfg.cases) in prov and "plumbing" not in summary
    assert (dst / "figures" / "snapshots.png").stat().st_size > 5000


def test_report_of_an_unfinished_tree_names_what_is_missing(tmp_path, capsys):
    dst = _copy(tmp_path)
    (dst / "4i" / "check.json").unlink()
    args = ["report", "--results", str(dst), "--fidelity", "default", "--config", str(ROOT / "config.yaml")]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "4i/check.json" in err and "not every case is finished" in err
    assert not (dst / "summary.csv").exists()
