"""Does the probe's factor carry to the workflow's own runs on this machine? (granmix/machine_speed.py)

Reads the finished runs of a results tree made here (run.json: wall time, CPU share, steps, N;
no simulation) whose every engine call started after the probe (machine_speed.json), so that
the probe's factor is a prediction of them, and writes, run by
run, what an atom-step cost (wall time x CPU share, as benchmarks/estimate_calibration.py takes
it), what granmix/cost.py prices it at on the calibration machines, their ratio, and the
probe's factor beside it: docs/benchmarks/STEM.{csv,md}.

    .venv/bin/python benchmarks/machine_speed.py --tree .runs/s40/results --probe .runs/probe_before/machine_speed.json
"""
from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

from _common import kept_run, write

from granmix import machine_speed

REFERENCE_MEDIAN_US = 0.180      # the mean of the reference rows' medians (0.178, 0.1817)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--tree", required=True, help="a results tree whose runs were made on this machine")
    ap.add_argument("--probe", required=True, help="machine_speed.json of a probe made before those runs")
    ap.add_argument("--stem", default="machine_speed")
    args = ap.parse_args()
    probe = json.loads(Path(args.probe).read_text())
    # the probe's factor as granmix/machine_speed.py takes it (its fastest repeat), also for a
    # record made when it took the median; the median's factor (over the reference rows' medians) beside it
    fastest, median = min(probe["us_all"]), statistics.median(probe["us_all"])
    factor, factor_median = machine_speed.factor_of(probe), median / REFERENCE_MEDIAN_US
    rows = []
    for run_json in sorted(Path(args.tree).glob("sims/*/*/*/run.json")):
        k = kept_run(run_json)
        r = k["record"]
        calls = r.get("engine_calls") or [{}]
        if "failed" in r or min(c.get("started", 0.0) for c in calls) < probe["measured_at"]:
            continue                       # only runs made after the probe: its prediction
        share = r.get("cpu_fraction")
        cost_s = r["wall_s"] * (share if share else 1.0)
        rows.append({"sim": r["sim"], "wet": k["wet"], "n_particles": r["n_particles"], "steps": r["steps"],
                     "wall_s": round(r["wall_s"], 1), "cpu_share": share,
                     "us_per_atom_step": round(cost_s / (r["steps"] * r["n_particles"]) * 1e6, 4),
                     "priced_us": round(k["estimated_s"] / (r["steps"] * r["n_particles"]) * 1e6, 4),
                     "measured_over_priced": round(cost_s / k["estimated_s"], 3),
                     "probe_factor": round(factor, 3), "probe_factor_median": round(factor_median, 3)})
        print(rows[-1])
    if not rows:
        raise SystemExit(f"{args.tree}: no finished run made after the probe")
    ratios = [r["measured_over_priced"] for r in rows]
    within = {name: sum(abs(x / f - 1) <= 0.2 for x in ratios)
              for name, f in (("fastest", factor), ("median", factor_median))}
    write(rows, args.stem,
          f"The workflow's own runs on this machine against the probe (`granmix probe`, {probe['repeats']} repeats: "
          f"fastest {fastest:.3f} us per atom-step, x{factor:.2f} the calibration machines' fastest "
          f"{machine_speed.REFERENCE_US:.4f}; median {median:.3f}, x{factor_median:.2f} their median {REFERENCE_MEDIAN_US:.3f}; "
          f"{probe.get('platform', '')}), `benchmarks/machine_speed.py`. An atom-step's "
          "cost is the run's wall time x its CPU share (run.json `cpu_fraction`), every engine call of it "
          "(lengthened runs: all their calls); `priced` is granmix/cost.py's (what `estimate` says for it) on the "
          f"calibration machines. Median measured / priced {statistics.median(ratios):.2f} "
          f"({min(ratios):.2f}-{max(ratios):.2f}) over {len(rows)} runs; within 20 % of the probe's factor: "
          f"{within['fastest']} of {len(rows)} (fastest repeat), {within['median']} (median).",
          ["sim", "wet", "N", "steps", "wall s", "CPU share", "us / atom-step", "priced us", "measured / priced",
           "probe (fastest)", "probe (median)"],
          lambda r: f"| {r['sim']} | {'wet' if r['wet'] else 'dry'} | {r['n_particles']} | {r['steps']} | "
                    f"{r['wall_s']:.0f} | {'' if r['cpu_share'] is None else format(r['cpu_share'], '.2f')} | "
                    f"{r['us_per_atom_step']:.3f} | {r['priced_us']:.3f} | {r['measured_over_priced']:.2f} | "
                    f"{r['probe_factor']:.2f} | {r['probe_factor_median']:.2f} |")


if __name__ == "__main__":
    main()
