"""docs/results/accuracy_revolutions: the 30-revolution runs' IS series (raw and shuffled floor),
plateau starts (is_series_30rev.png), and one row per run (runs.csv), from re-measured is.json:
    .venv/bin/python docs/results/accuracy_revolutions/figure.py DST_RESULTS/accuracy docs/results/accuracy_revolutions"""
import csv
import json
import sys
from pathlib import Path
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
src, out = Path(sys.argv[1]), Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
rows = []
for point in ("base", "revolutions-30"):
    for f in sorted((src / point / "sims").glob("*/is.json")):
        j = json.loads(f.read_text())
        m, raw = j["IS_cells_corr"], j["IS_cells"]
        fl = j["flow"]
        rows.append({"point": point, "run": f.parent.name, "n_particles": j["n_particles"],
                     "revolutions": round(j["revolutions"], 3), "wall_s": round(j["wall_s"], 1),
                     "plateau_revolution": None if j["plateau_revolution"] is None else round(j["plateau_revolution"], 2),
                     "stationary": raw.get("stationary"), "reason": raw.get("reason", ""),
                     "IS_cells_corr": m["mean"], "IS_cells_corr_sem": m["sem"],
                     # the angle test (a record of stop 20 on keeps it under angle_regime)
                     "regime": fl.get("angle_regime", fl["regime"]), "angle_spread_deg": round(fl["angle_spread_deg"], 2),
                     "angle_spread_err_deg": round(fl.get("angle_spread_err_deg") or 0, 2),
                     "angle_mean_deg": round(fl["angle_mean_deg"], 2)})
with open(out / "runs.csv", "w", newline="") as fh:
    w = csv.DictWriter(fh, fieldnames=list(rows[0]))
    w.writeheader()
    w.writerows(rows)
fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
for ax, case in zip(axes.flat, ("4c", "4i", "5a", "5b")):
    for run, col in ((case, "#1b9e77"), (case + "+r2", "#d95f02")):
        f = src / "revolutions-30" / "sims" / run / "is.json"
        j = json.loads(f.read_text())
        rev = j["revolution_series"]
        ax.plot(rev, j["IS_cells"]["series"], color=col, lw=1, label=f"{run}: IS_cells")
        ax.plot(rev, j["IS_cells_floor"]["series"], color=col, lw=0.8, ls=":", label=f"{run}: shuffled floor")
        if j["plateau_revolution"] is not None:
            ax.axvline(j["plateau_revolution"], color=col, lw=0.8, ls="--")
    ax.axvline(5.0, color="k", lw=0.6)
    ax.set_title(f"{case} ({'wet' if case in ('4i', '5b') else 'dry'}); dashed: plateau start; black: 5 revolutions (default)",
                 fontsize=8)
    ax.set_ylabel("IS_cells (raw)")
    ax.legend(fontsize=6)
for ax in axes[1]:
    ax.set_xlabel("revolutions")
fig.tight_layout()
fig.savefig(out / "is_series_30rev.png", dpi=100)
print(len(rows), "rows")
