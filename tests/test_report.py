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
    # runs kept before run.json carried provenance: one row of unknowns naming every simulated
    # case; the unresolved ones (never simulated) are named as such, not as unknowns
    never = [c for c in cfg.cases if json.loads((dst / c / "is.json").read_text()).get("unresolved")]
    assert never == ["4a", "4d", "4g", "4j"]
    assert "<td>?</td>" in prov and " ".join(c for c in cfg.cases if c not in never) in prov
    assert f"Not simulated (unresolved: below the resolution floor): {' '.join(never)}." in prov
    assert "plumbing" not in summary
    assert (dst / "figures" / "snapshots.png").stat().st_size > 5000


def test_report_of_an_unfinished_tree_names_what_is_missing(tmp_path, capsys):
    dst = _copy(tmp_path)
    (dst / "4i" / "check.json").unlink()
    args = ["report", "--results", str(dst), "--fidelity", "default", "--config", str(ROOT / "config.yaml")]
    assert cli.main(args) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "4i/check.json" in err and "not every case is finished" in err
    assert not (dst / "summary.csv").exists()


def test_every_case_that_ran_is_drawn_with_what_it_found(tmp_path):
    """The phase diagrams mark not_stationary and unresolved as such (not as `not run`), and the
    change-vs-Re figure draws an unjudged change where a case has no verdict, never an empty plot."""
    from granmix import report
    dst = _copy(tmp_path)
    cfg = config.load(ROOT / "config.yaml", "default")
    pts = {p["case"]: p for p in report.case_points(cfg, dst)}
    for case, p in pts.items():
        ck = json.loads((dst / case / "check.json").read_text())
        assert p["verdict"] == ck["verdict"] and p["verdict"] in report.VERDICT_STYLE
        if ck["verdict"] in ("regime_mismatch", "not_stationary"):      # ran, judged nothing
            assert p["change"] is None and p["unjudged"] == ck["all_measures"][cfg.analysis.verdict_measure]["change_pct"]
    assert {p["verdict"] for p in pts.values()} >= {"not_stationary", "unresolved"}
    import matplotlib.pyplot as plt
    drawn = []
    real_savefig = plt.Figure.savefig
    plt.Figure.savefig = lambda fig, out, **kw: drawn.append(fig) or real_savefig(fig, out, **kw)
    try:
        report.fig_change_vs_re(cfg, dst, tmp_path / "change.png")
    finally:
        plt.Figure.savefig = real_savefig
    ax = drawn[0].axes[0]
    labels = [t.get_text() for t in ax.texts]
    assert sorted(labels) == sorted(c for c, p in pts.items() if p["unjudged"] is not None or p["change"] is not None)
    assert any("unjudged change, no verdict" in t.get_text() for t in ax.get_legend().get_texts())


LONG_BOND = ROOT / "docs" / "results" / "long_bond_k4"


def test_a_second_protocol_is_shown_beside_and_judged_again_only_on_a_page_of_its_own(tmp_path, capsys):
    """report --beside on two committed trees (full cohesion at stop 17, long_bond at stops 20-22):
    each wet case under both; --rejudge needs --out and leaves both trees' files as they were;
    bad inputs are refused in one line."""
    full, bond = _copy(tmp_path), tmp_path / "bond"
    shutil.copytree(LONG_BOND, bond)
    shutil.rmtree(bond / "4k")                                            # a case the tree has not run
    kept = {p: p.read_bytes() for p in [*full.rglob("*.json"), *bond.rglob("*.json")]}
    base = ["report", "--config", str(ROOT / "config.yaml"), "--results", str(full)]
    refused = {
        "--rejudge: the page's verdicts would differ": ["--beside", f"{bond}=bond", "--rejudge"],
        "its cases are of profile default, not --fidelity long_bond": ["--fidelity", "long_bond"],
        "no case is.json": ["--beside", f"{bond / 'sims' / 'long_bond' / 'lammps'}=runs"],
        "two trees labelled alike": ["--beside", f"{bond}=x", "--beside", f"{bond}=x"],
        "no such folder": ["--beside", str(tmp_path / "nope")]}
    for message, extra in refused.items():
        assert cli.main(base + extra) == 2
        err = capsys.readouterr().err.strip()
        assert message in err and "\n" not in err, (extra, err)
    page = tmp_path / "page"
    assert cli.main(base + ["--beside", f"{bond}=bond", "--rejudge", "--out", str(page)]) == 0
    assert {p: p.read_bytes() for p in kept} == kept                      # neither tree touched
    rows = {r["case"]: r for r in csv.DictReader((page / "beside.csv").open())}
    for case in ("4i", "5b", "4l", "7d", "3b", "4f", "4e", "4h"):         # as the tree's own check.json
        ck = json.loads((bond / case / "check.json").read_text())
        assert rows[case]["bond: verdict"] == ck["verdict"], case
    assert rows["4i"]["bond: judged on"] == "+19.0 +- 3.0 %" and rows["4i"]["bond: K"] == "4"
    assert rows["7b"]["runs of"] == "4i" and rows["4k"]["bond: verdict"] == "not run"
    assert rows["4d"]["bond: verdict"] == "unresolved"
    html = (page / "report.html").read_text()
    assert "judged again by this code" in html and "Side by side" in html
