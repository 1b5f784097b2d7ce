"""How this folder was made (stop 15): re-measure the accuracy study's finished runs with this
checkout's analysis and rebuild its ladder for the given points, without an engine run:
    .venv/bin/python docs/results/accuracy_revolutions/remeasure.py SRC_RESULTS DST_RESULTS base,revolutions-30
SRC_RESULTS: the results/ of the worktree that ran them (.runs/s16/results at bd14c62); the
dumps are hard-linked, not copied. Then figure.py DST_RESULTS/accuracy this folder."""
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(ROOT))
from granmix import accuracy, config, pipeline
src, dst = Path(sys.argv[1]), Path(sys.argv[2])
raw = config.load_raw(ROOT / "config.yaml")
cfg = config.parse(raw)
pts = accuracy.points(raw, cfg, "accuracy")
keep = sys.argv[3].split(",") if len(sys.argv) > 3 else list(pts)
pts = {k: v for k, v in pts.items() if k in keep}
scenes = accuracy.scenes(pts)
runs = accuracy.runs(pts, scenes)
done = 0
for (point, run), (p2, r2) in sorted(runs.items()):
    s = src / "accuracy" / p2 / "sims" / r2
    d = dst / "accuracy" / p2 / "sims" / r2
    if not (s / "run.json").exists() or (d / "is.json").exists():
        continue
    d.mkdir(parents=True, exist_ok=True)
    for f in ("scene.json", "run.json", pipeline.DUMP):
        if not (d / f).exists():
            try:
                (d / f).hardlink_to(s / f)
            except OSError:
                shutil.copy(s / f, d / f)
    accuracy.measure_or_record(pts[p2].cfg, d, d / "is.json")
    done += 1
print("measured", done)
out = dst / "accuracy"
rows = accuracy.build(pts, runs, out, out / "ladder.csv", out / "ladder.md", out / "pareto.png", scenes)
print(len(rows), "rows")
