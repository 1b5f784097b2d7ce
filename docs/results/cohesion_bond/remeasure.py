"""(stop 19, kept with its results) Measure the cohesion study's runs again with this code (rest fraction, judge rule) and
rebuild its table; the runs themselves are untouched.
    remeasure.py ROOT measure K N     (every N-th run from the K-th)
    remeasure.py ROOT build OUT"""
import sys
from pathlib import Path
sys.path.insert(0, "/work/main")
from granmix import accuracy, config

root, mode = Path(sys.argv[1]), sys.argv[2]
raw = config.load_raw("/work/main/config.yaml")
cfg = config.parse(raw)
pts = accuracy.points(raw, cfg, "cohesion")
scns = accuracy.scenes(pts)
run_map = accuracy.runs(pts, scns)
if mode == "measure":
    k, n = int(sys.argv[3]), int(sys.argv[4])
    for i, (point, run) in enumerate(sorted(set(run_map.values()))):
        if i % n == k:
            d = accuracy.sim_dir(root, point, run)
            accuracy.measure_or_record(pts[point].cfg, d, d / "is.json")
            print("measured", point, run, flush=True)
else:
    out = Path(sys.argv[3])
    out.mkdir(parents=True, exist_ok=True)
    accuracy.build(pts, run_map, root, out / "ladder.csv", out / "ladder.md", out / "pareto.png", scns)
    print("table built")
