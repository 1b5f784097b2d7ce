"""What each optional effect of a deck costs per step, with against without, side by side.

One scene (4c dry / 4i wet particles, default profile, N ~ 2000) rendered by granmix with
one effect added at a time on top of the plain dry contact deck: the in-deck guards, the
frame dumps, the checkpoints, the capillary bridge, its viscous force, and the tabulated
capillary model instead. All variants run interleaved in one session. Writes
docs/benchmarks/effect_cost.{csv,md,png}. Run on an otherwise idle machine:

    .venv/bin/python benchmarks/effect_cost.py [--repeats 3] [--steps 3000]
"""
from __future__ import annotations

import copy
import re
import statistics
from pathlib import Path

import yaml

from _common import OUT, ROOT, arguments, loop_time, write
from granmix import config, scene
from granmix.engines import lammps


def variants(cfg_bridge, cfg_table, steps: int) -> dict[str, scene.Scene]:
    dry = scene.derive(cfg_bridge, "4c")
    wet = scene.derive(cfg_bridge, "4i")
    table = scene.derive(cfg_table, "4i")

    def plain(s):
        s = copy.deepcopy(s)
        s.rotate_steps, s.dump_every, s.guard_every, s.checkpoint_every = steps, steps, 0, 0
        return s

    out = {"dry contacts only": plain(dry)}
    s = plain(dry); s.guard_every = dry.guard_every; out["+ guards"] = s
    s = plain(dry); s.dump_every = max(1, steps // 3); s.rotate_steps = 3 * s.dump_every
    out["+ dumps (3 per run)"] = s
    s = plain(dry); s.checkpoint_every = max(1, steps // 3); out["+ checkpoints (3 per run)"] = s
    s = plain(wet); s.viscosity, s.viscous_min_gap = 0.0, 0.0; out["+ capillary bridge"] = s
    out["+ bridge + viscous"] = plain(wet)
    out["+ capillary table (instead)"] = plain(table)
    return out


def main() -> None:
    args = arguments("effects").parse_args()
    raw = yaml.load((ROOT / "config.yaml").read_text(), Loader=config._Loader)
    raw["profiles"]["default"]["settle_s"] = args.settle
    cfg_bridge = config.parse(raw, "default")
    raw["profiles"]["default"]["capillary"] = "table"
    cfg_table = config.parse(raw, "default")
    prepared = {}
    for name, s in variants(cfg_bridge, cfg_table, args.steps).items():
        d = Path(args.work) / re.sub(r"[^a-z0-9]+", "_", name).strip("_")
        counts = lammps.write(s, d)
        prepared[name] = (d, counts["n_particles"], s.settle_steps)
    times = {v: [] for v in prepared}
    for _ in range(args.repeats):
        for v, (d, _, _) in prepared.items():
            lammps.run(d / "in.lammps", d, label=f"benchmark {v}")
            times[v].append(loop_time((d / "log.lammps").read_text()))
    base = statistics.median(times["dry contacts only"]) / prepared["dry contacts only"][1]
    rows = []
    for v, (d, n, _) in prepared.items():
        t = statistics.median(times[v])
        rows.append({"variant": v, "n_particles": n, "steps": args.steps, "loop_s_median": round(t, 4),
                     "loop_s_all": " ".join(f"{x:.3f}" for x in times[v]),
                     "us_per_atom_step": round(t / (n * args.steps) * 1e6, 4),
                     "ratio_to_dry_contacts": round(t / n / base, 3)})
        print(rows[-1])
    write(rows, "effect_cost",
          f"Cost per step of each optional effect, median of {args.repeats} interleaved runs of "
          f"{args.steps} rotating steps, `benchmarks/effect_cost.py`.",
          ["variant", "us / atom-step", "x dry contacts"],
          lambda r: f"| {r['variant']} | {r['us_per_atom_step']:.3f} | {r['ratio_to_dry_contacts']:.2f} |")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.barh([r["variant"] for r in rows][::-1], [r["ratio_to_dry_contacts"] for r in rows][::-1])
    ax.axvline(1.0, color="k", lw=0.8)
    ax.set_xlabel("cost per atom-step / dry contacts only")
    fig.tight_layout()
    fig.savefig(OUT / "effect_cost.png", dpi=120)


if __name__ == "__main__":
    main()
