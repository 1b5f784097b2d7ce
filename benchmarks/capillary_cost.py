"""What the capillary models cost per step: dry vs table vs bridge (with and without viscosity).

Runs granmix's own decks of a dry/wet pair (default 4c/4i: 0.75 / 1.0 mm glass, 20 deg) at two sizes,
all variants interleaved in one session so that machine noise hits them alike, and
writes docs/benchmarks/capillary_cost.{csv,md,png}. Run on an otherwise idle machine:

    .venv/bin/python benchmarks/capillary_cost.py [--repeats 3] [--steps 3000]
"""
from __future__ import annotations

import json
import re
import statistics
from pathlib import Path

import yaml

from _common import OUT, ROOT, arguments, interleaved, write
from granmix import config, scene
from granmix.engines import lammps
VARIANTS = {                     # name: (dry or wet sim of the pair, capillary, keep viscosity)
    "dry": (0, "bridge", True),
    "table": (1, "table", True),
    "bridge": (1, "bridge", True),
    "bridge, no viscosity": (1, "bridge", False),
}


def prepare(raw: dict, n: int, variant: str, steps: int, workdir: Path, pair=("4c", "4i")) -> dict:
    k, cap, visc = VARIANTS[variant]
    sim = pair[k]
    r = json.loads(json.dumps(raw))
    prof = r["profiles"]["default"] | {"min_particles": n, "capillary": cap, "settle_s": 0.15}
    r["profiles"]["bench"] = prof
    cfg = config.parse(r, "bench")
    s = scene.derive(cfg, sim)
    if not visc:
        s.viscosity, s.viscous_min_gap = 0.0, 0.0
    s.rotate_steps = steps
    s.dump_every = steps                       # one frame at the start and the end
    counts = lammps.write(s, workdir)
    return counts | {"steps": steps}


def main() -> None:
    ap = arguments("capillary", settle=None)
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 8000])
    ap.add_argument("--pair", nargs=2, default=["4c", "4i"], metavar=("DRY", "WET"),
                    help="dry and wet case (4a 4d: the 4:1 size ratio)")
    ap.add_argument("--tag", default="", help="suffix of the output files")
    args = ap.parse_args()
    raw = yaml.load((ROOT / "config.yaml").read_text(), Loader=config._Loader)
    rows = []
    for n in args.sizes:
        prepared = {}
        for v in VARIANTS:
            d = Path(args.work) / f"n{n}" / re.sub(r"[^a-z]+", "_", v)
            prepared[v] = (d, prepare(raw, n, v, args.steps, d, tuple(args.pair)))
        times = interleaved({v: d for v, (d, _) in prepared.items()}, args.repeats, f"N={n}")
        dry = statistics.median(times["dry"]) / prepared["dry"][1]["n_particles"]
        for v, (d, info) in prepared.items():
            t = statistics.median(times[v])
            per = t / info["n_particles"]
            rows.append({"pair": "/".join(args.pair), "N_target": n, "variant": v, "n_particles": info["n_particles"],
                         "steps": args.steps, "loop_s_median": round(t, 4),
                         "loop_s_all": " ".join(f"{x:.3f}" for x in times[v]),
                         "us_per_atom_step": round(t / (info["n_particles"] * args.steps) * 1e6, 4),
                         "ratio_to_dry": round(per / dry, 3)})
            print(rows[-1])
    write(rows, f"capillary_cost{args.tag}",
          f"Serial cost per step of the rotating drum ({'/'.join(args.pair)}), median of {args.repeats} "
          f"interleaved runs of {args.steps} steps (LAMMPS loop time), `benchmarks/capillary_cost.py`.",
          ["N", "variant", "us / atom-step", "x dry"],
          lambda r: f"| {r['n_particles']} | {r['variant']} | {r['us_per_atom_step']:.3f} | {r['ratio_to_dry']:.2f} |")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5))
    names = list(VARIANTS)
    width = 0.8 / len(args.sizes)
    for k, n in enumerate(args.sizes):
        vals = [next(r["ratio_to_dry"] for r in rows if r["N_target"] == n and r["variant"] == v) for v in names]
        ax.bar([i + k * width for i in range(len(names))], vals, width, label=f"N ~ {n}")
    ax.axhline(1.3, color="k", ls="--", lw=1, label="target 1.3x dry")
    ax.set_xticks([i + width * (len(args.sizes) - 1) / 2 for i in range(len(names))], names)
    ax.set_ylabel("cost per atom-step / dry")
    ax.legend(frameon=False)
    fig.tight_layout()
    fig.savefig(OUT / f"capillary_cost{args.tag}.png", dpi=120)


if __name__ == "__main__":
    main()
