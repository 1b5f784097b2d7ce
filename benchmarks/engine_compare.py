"""LAMMPS and LIGGGHTS side by side (#12, #13): granmix's own decks of one dry/wet pair on both
engines, per atom-step of the rotating run, every variant interleaved in one session so that
the machine's noise hits them alike; the median and the spread of the repeats. LAMMPS with
granmix/contact (the default) and with pair granular (LAMMPS' own Hertz-Mindlin, the closest
to LIGGGHTS' generic kernel). Writes docs/benchmarks/engine_compare.{csv,md}. Run on an
otherwise idle machine (nothing else simulating):

    .venv/bin/python benchmarks/engine_compare.py [--repeats 3] [--revolutions 0.4]
"""
from __future__ import annotations

import dataclasses
import statistics
from pathlib import Path

from _common import arguments, interleaved, write

from granmix import config, engines, scene

VARIANTS = {                 # name: (dry 0 / wet 1, engine, contact_style)
    "dry lammps granmix": (0, "lammps", "granmix"),
    "dry lammps granular": (0, "lammps", "granular"),
    "dry liggghts": (0, "liggghts", "granmix"),
    "wet lammps granmix": (1, "lammps", "granmix"),
    "wet lammps granular": (1, "lammps", "granular"),
    "wet liggghts": (1, "liggghts", "granmix"),
}


def prepare(cfg, pair, variant: str, revolutions: float, workdir: Path) -> dict:
    k, engine, style = VARIANTS[variant]
    s = scene.derive(cfg, pair[k])
    rotate = max(s.dump_every, round(s.rotate_steps * revolutions / s.revolutions / s.dump_every) * s.dump_every)
    s = dataclasses.replace(s, engine=engine, contact_style=style, rotate_steps=rotate, checkpoint_every=0,
                            revolutions=revolutions)
    info = engines.get(engine).write(s, workdir)
    return info | {"steps": rotate, "engine": engine}


def main() -> None:
    ap = arguments("engine_compare", settle=None)
    ap.add_argument("--revolutions", type=float, default=0.4, help="timed rotation (after settling)")
    ap.add_argument("--pair", nargs=2, default=["4c", "4i"])
    args = ap.parse_args()
    if engines.get("liggghts").missing():
        raise SystemExit(engines.get("liggghts").missing())
    cfg = config.load(fidelity="default")
    work = Path(args.work)
    info = {v: prepare(cfg, args.pair, v, args.revolutions, work / v.replace(" ", "_")) for v in VARIANTS}
    decks = {v: work / v.replace(" ", "_") for v in VARIANTS}
    times = interleaved(decks, args.repeats, "engine_compare", {v: VARIANTS[v][1] for v in VARIANTS})
    rows = []
    for v, ts in times.items():
        us = [t / (info[v]["steps"] * info[v]["n_particles"]) * 1e6 for t in ts]
        rows.append({"variant": v, "engine": info[v]["engine"], "n_particles": info[v]["n_particles"],
                     "steps": info[v]["steps"], "us_per_atom_step_median": statistics.median(us),
                     "spread_pct": 100 * (max(us) - min(us)) / statistics.median(us),
                     "repeats": len(us), "us_per_atom_step_all": " ".join(f"{u:.4f}" for u in us)})
    base = {r["variant"].split()[0]: r["us_per_atom_step_median"] for r in rows if "granmix" in r["variant"]}
    for r in rows:
        r["x_lammps_granmix"] = r["us_per_atom_step_median"] / base[r["variant"].split()[0]]
    write(rows, "engine_compare",
          f"granmix's decks of {args.pair[0]}/{args.pair[1]} (profile default, N = {rows[0]['n_particles']}), "
          f"{args.revolutions:g} revolutions timed after settling, 1 core each, {args.repeats} interleaved "
          "repeats. `x` is the median over LAMMPS granmix/contact's of the same side (dry or wet).",
          ["variant", "us/atom-step (median)", "spread", "x lammps granmix"],
          lambda r: f"| {r['variant']} | {r['us_per_atom_step_median']:.3f} | {r['spread_pct']:.0f} % | "
                    f"{r['x_lammps_granmix']:.2f} |")


if __name__ == "__main__":
    main()
