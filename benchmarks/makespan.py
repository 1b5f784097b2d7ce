"""How tightly a workflow run packed its engines onto the cores (#12 item 3): from the kept
run.json of every simulation of one run of the DAG (each engine call's start and wall time),
the engines' makespan (first start to last end) against core-seconds / cores, and the
estimate (granmix/cost.py) against the measured time per run. Writes
docs/benchmarks/makespan_<name>.{csv,md,png}. No simulation: it reads kept JSON only.

    .venv/bin/python benchmarks/makespan.py --sims docs/results/default_granmix/sims/default/lammps \\
        --name default_granmix [--cores 2] [--dag-wall-s 3600]
"""
from __future__ import annotations

import argparse
from pathlib import Path

from _common import OUT, ROOT, kept_run, write


def calls(sims: Path) -> list[dict]:
    """Every engine call of every run in the folder, with the run's cost estimate."""
    out = []
    kept = (ROOT / "docs" / "results").resolve()
    tree = sims.resolve().relative_to(kept).parts[0] if sims.resolve().is_relative_to(kept) else None
    for run_json in sorted(sims.glob("*/run.json")):
        k = kept_run(run_json, tree)
        r, wet, est = k["record"], k["wet"], k["estimated_s"]
        for c in r["engine_calls"]:
            out.append({"run": run_json.parent.name, "wet": wet, "n_particles": r["n_particles"],
                        "ranks": c.get("ranks", 1), "started": c["started"], "wall_s": c["wall_s"],
                        "run_wall_s": r["wall_s"], "estimated_s": est, "outcome": c.get("outcome")})
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--sims", required=True, help="folder of one DAG run's simulations (results/sims/<profile>)")
    ap.add_argument("--name", required=True)
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--dag-wall-s", type=float, default=None, help="the whole DAG's wall time, if measured")
    ap.add_argument("--since", type=float, default=None,
                    help="only the engine calls started after this time (epoch s): a DAG run that continued "
                         "runs finished by an earlier one (their estimates are of whole runs: not compared)")
    args = ap.parse_args()
    rows = calls(Path(args.sims))
    if args.since is not None:
        rows = [r for r in rows if r["started"] >= args.since]
    if not rows:
        raise SystemExit(f"{args.sims}: no engine call" + (" started after --since" if args.since is not None else ""))
    t0 = min(r["started"] for r in rows)
    end = max(r["started"] + r["wall_s"] for r in rows)
    core_s = sum(r["wall_s"] * r["ranks"] for r in rows)
    est = sum({r["run"]: r["estimated_s"] for r in rows}.values())
    measured = sum({r["run"]: r["run_wall_s"] for r in rows}.values())
    for r in rows:
        r["start_s"] = r["started"] - t0
    makespan = end - t0
    lines = [f"- engines' makespan (first start to last end): {makespan / 60:.1f} min",
             f"- engine core-seconds: {core_s:.0f} ({core_s / 60:.0f} core-min); / {args.cores} cores = "
             f"{core_s / args.cores / 60:.1f} min: makespan = {makespan / (core_s / args.cores):.3f} x that",
             f"- estimated (granmix/cost.py): {est / 60:.0f} core-min; measured "
             f"{measured / 60:.0f} (x{measured / est:.2f})" if args.since is None else
             "- only the calls of this DAG run: it continued runs an earlier one finished, so the estimates "
             "(of whole runs) are not compared"]
    if args.dag_wall_s:
        lines.append(f"- the whole DAG (Snakemake start to end): {args.dag_wall_s / 60:.1f} min")
    intro = (f"# Makespan of `{args.name}`\n\n" + "\n".join(lines) +
             f"\n\nMade by `.venv/bin/python benchmarks/makespan.py --sims {args.sims} --name {args.name}"
             + (f" --since {args.since:.0f}" if args.since is not None else "") + "`.")
    rows.sort(key=lambda r: r["started"])
    write([{k: v for k, v in r.items() if k != "started"} for r in rows], f"makespan_{args.name}", intro,
          ["run", "N", "wet", "start (min)", "wall (min)", "estimated (min)", "measured / estimated"],
          lambda r: (f"| {r['run']} | {r['n_particles']} | {'wet' if r['wet'] else 'dry'} | {r['start_s'] / 60:.1f} | "
                     f"{r['wall_s'] / 60:.1f} | " + (f"{r['estimated_s'] / 60:.1f} | {r['run_wall_s'] / r['estimated_s']:.2f} |"
                                                     if args.since is None else "- | - |")))
    _gantt(rows, OUT / f"makespan_{args.name}.png", args.cores, makespan)
    print(intro)


def _gantt(rows, path, cores, makespan) -> None:
    """One bar per engine call on the lane it ran in (lanes assigned greedily by start time)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    free = [0.0] * cores
    fig, ax = plt.subplots(figsize=(9, 2.2))
    for r in rows:
        lane = min(range(cores), key=lambda k: (free[k] > r["start_s"] + 1.0, free[k]))
        free[lane] = r["start_s"] + r["wall_s"]
        ax.barh(lane, r["wall_s"] / 60, left=r["start_s"] / 60, color="tab:blue" if r["wet"] else "tab:orange",
                edgecolor="k", linewidth=0.5)
        ax.text((r["start_s"] + r["wall_s"] / 2) / 60, lane, r["run"], ha="center", va="center", fontsize=6)
    ax.set_yticks(range(cores), [f"core {k + 1}" for k in range(cores)])
    ax.set_xlabel("minutes since the first engine started (orange dry, blue wet)")
    ax.set_xlim(0, makespan / 60 * 1.01)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


if __name__ == "__main__":
    main()
