"""`snakemake --report` after a smoke `all`: the summary table and report page are in it,
byte for byte, under their category and with their captions (Snakefile: report(...) flags,
report/*.rst)."""
import csv
import io
import json
import re
import subprocess
import sys
import zipfile

import pytest


pytestmark = pytest.mark.engine


def _js_object(page: str, name: str):
    """The JSON literal of `var <name> = {...}` in Snakemake's report page."""
    m = re.search(rf"var {name} = (?=\{{)", page)
    assert m, f"no `var {name}` object in the report page"
    return json.JSONDecoder().raw_decode(page, m.end())[0]


def test_snakemake_report_carries_the_summary_and_the_page(smoke_all, tmp_path):
    out = tmp_path / "report.zip"
    proc = subprocess.run([sys.executable, "-m", "snakemake", "--config", "fidelity=smoke", "--report", str(out)],
                          cwd=smoke_all, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr[-3000:]
    with zipfile.ZipFile(out) as z:
        page = z.read("report/report.html").decode()
        results = _js_object(page, "results")
        # both outputs under "Verdicts", each stored in the archive as it is in results/
        assert sorted(_js_object(page, "categories")["Verdicts"]["Other"]) == \
            ["results/report.html", "results/summary.csv"]
        for rel in ("results/summary.csv", "results/report.html"):
            assert z.read("report/" + results[rel]["data_uri"]) == (smoke_all / rel).read_bytes(), rel
        rows = list(csv.DictReader(io.StringIO(z.read("report/" + results["results/summary.csv"]["data_uri"])
                                               .decode())))
    assert len(rows) == 20 and {r["profile"] for r in rows} == {"smoke"}
    assert {r["verdict"] for r in rows if r["wet"] == "True"} == {"unresolved"}
    # the captions (report/*.rst rendered by docutils) and the workflow's description
    caption = results["results/summary.csv"]["caption"]
    assert "only when the change excludes zero" in caption
    assert all(v in caption for v in ("regime_mismatch", "not_stationary", "unresolved"))
    assert "granmix's own report page" in results["results/report.html"]["caption"]
    assert "cohesive mixing in a rotating drum" in page
