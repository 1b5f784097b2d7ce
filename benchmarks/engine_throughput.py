"""Engine throughput: granmix's generated decks against a minimal hand-written deck of the
same scene, dry and wet, serial and on 2 MPI ranks (plain brick split, and tiled RCB).

The minimal deck is what a LAMMPS user would write for the drum by hand: the same
data file, contact law, wall, gravity and integrator, none of granmix's guards,
thermo columns, dumps or checkpoints. All variants run interleaved in one session
so machine noise hits them alike. Writes docs/benchmarks/engine_throughput.{csv,md,png}.
Run on an otherwise idle machine:

    .venv/bin/python benchmarks/engine_throughput.py [--repeats 3] [--steps 3000]
"""
from __future__ import annotations

import re
import statistics
from pathlib import Path

import yaml

from _common import OUT, ROOT, arguments, loop_time, write
from granmix import config, scene
from granmix.engines.lammps import deck
from granmix.engines import lammps
SCENES = {"dry": "4c", "wet": "4i"}

MINIMAL = """units si
atom_style sphere
boundary f f p
newton off
comm_modify vel yes
{comm}
read_data data.init
{bridge_setup}
neighbor {skin} multi
neigh_modify delay 0 every 1 check yes
variable theta equal {omega}*(time-{t0})
region drum cylinder z 0 0 {R} INF INF side in open 1 open 2 rotate v_theta 0 0 0 0 0 1
fix wall all wall/gran/region granular {wall_contact} region drum
fix gravity all gravity 9.81 vector 0 -1 0
fix integrate all nve/sphere
timestep {dt}
{balance}
thermo {thermo}
run {settle}
run {steps}
"""


def minimal_deck(s: scene.Scene, plugin_path: str | None, steps: int, tiled: bool) -> str:
    contact = deck.contact_args(s, s.friction)
    if s.capillary == "bridge":
        coeffs = "\n".join(f"pair_coeff {b.i} {b.j} granmix/bridge {b.law.cos_theta:.10g}" for b in s.bridges)
        visc = f" viscosity {s.viscosity:g} {s.viscous_min_gap:g}" if s.viscosity > 0 else ""
        setup = (f"fix bridges all property/atom i2_bridge {s.max_bridges} ghost no\n"
                 f"plugin load {plugin_path}\n"
                 f"pair_style hybrid/overlay granular granmix/bridge {s.gamma:.10g} {s.max_bridges}{visc}\n"
                 f"pair_coeff * * granular {contact}\n{coeffs}")
    else:
        setup = f"pair_style granular\npair_coeff * * {contact}"
    return MINIMAL.format(
        comm="comm_style tiled" if tiled else "", bridge_setup=setup, skin=f"{s.skin:.6g}",
        omega=f"{s.omega:.10g}", t0=f"{s.settle_time:.10g}", R=f"{s.drum_radius:.10g}",
        wall_contact=deck.contact_args(s, s.wall_friction), dt=f"{s.timestep:.10g}",
        balance="fix lb all balance 1000 1.1 rcb" if tiled else "", thermo=max(steps, 1),
        settle=s.settle_steps, steps=steps)


def main() -> None:
    args = arguments("throughput").parse_args()
    raw = yaml.load((ROOT / "config.yaml").read_text(), Loader=config._Loader)
    raw["profiles"]["default"]["settle_s"] = args.settle
    cfg = config.parse(raw, "default")
    variants = {}                 # name: (dir, deck file, ranks, n)
    for kind, sim in SCENES.items():
        s = scene.derive(cfg, sim)
        s.rotate_steps = args.steps
        s.dump_every = args.steps
        s.checkpoint_every = 0
        base = Path(args.work) / kind
        counts = lammps.write(s, base)
        plugin_path = None
        if s.capillary == "bridge":
            plugin_path = re.search(r"^plugin +load (\S+)", (base / "in.lammps").read_text(), re.M)[1]
        (base / "minimal.lammps").write_text(minimal_deck(s, plugin_path, args.steps, tiled=False))
        (base / "minimal_tiled.lammps").write_text(minimal_deck(s, plugin_path, args.steps, tiled=True))
        n = counts["n_particles"]
        variants[f"{kind} granmix 1 rank"] = (base, "in.lammps", 1, n)
        variants[f"{kind} minimal 1 rank"] = (base, "minimal.lammps", 1, n)
        variants[f"{kind} minimal 2 ranks brick"] = (base, "minimal.lammps", 2, n)
        variants[f"{kind} minimal 2 ranks tiled rcb"] = (base, "minimal_tiled.lammps", 2, n)
    times = {v: [] for v in variants}
    for _ in range(args.repeats):
        for v, (d, f, ranks, _) in variants.items():
            log = f"log.{re.sub(r'[^a-z0-9]+', '_', v)}"
            lammps.run(d / f, d, log_name=log, ranks=ranks, label=f"benchmark {v}")
            times[v].append(loop_time((d / log).read_text()))
    rows = []
    for v, (d, f, ranks, n) in variants.items():
        t = statistics.median(times[v])
        kind = v.split()[0]
        ref = statistics.median(times[f"{kind} minimal 1 rank"])
        rows.append({"variant": v, "n_particles": n, "steps": args.steps, "ranks": ranks,
                     "loop_s_median": round(t, 4), "loop_s_all": " ".join(f"{x:.3f}" for x in times[v]),
                     "atom_steps_per_s": round(n * args.steps / t),
                     "time_vs_minimal_serial": round(t / ref, 3)})
        print(rows[-1])
    write(rows, "engine_throughput",
          f"Median of {args.repeats} interleaved runs of {args.steps} rotating steps (LAMMPS loop time), "
          "`benchmarks/engine_throughput.py`.",
          ["variant", "N", "atom-steps / s", "time / minimal serial"],
          lambda r: f"| {r['variant']} | {r['n_particles']} | {r['atom_steps_per_s']:,} | "
                    f"{r['time_vs_minimal_serial']:.3f} |")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3.6))
    ax.barh([r["variant"] for r in rows][::-1], [r["atom_steps_per_s"] for r in rows][::-1])
    ax.set_xlabel("atom-steps per second")
    fig.tight_layout()
    fig.savefig(OUT / "engine_throughput.png", dpi=120)


if __name__ == "__main__":
    main()
