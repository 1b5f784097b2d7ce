"""What the fused contact kernel buys (#12): pair granular / gran/hertz/history / granmix/contact
dry, and the overlay granular + granmix/bridge against granmix/contact wet, per atom-step; and
what this stop's kernel buys over the earlier one (`..., earlier kernel`: the same deck
loading the plugin built from the sources of git revision --earlier with that revision's
compiler flags).

granmix's own decks of a dry/wet pair (4c/4i and the 4:1 pair 4a/4d) at two sizes, only
`contact_style` (or the plugin build) changed, every variant interleaved in one session so that
machine noise hits them alike; the median and the spread of the repeats. Writes
docs/benchmarks/contact_kernel.{csv,md,png}. Run on an otherwise idle machine (nothing else
simulating):

    .venv/bin/python benchmarks/contact_kernel.py [--repeats 3] [--steps 3000] [--sizes 2000 8000] [--earlier REV]
        [--variants NAME ...] [--stem contact_kernel]

`--variants` runs only those and dry granmix (every row's "x dry granmix"; "x dry granular" only
when dry granular is among them); `--stem` writes docs/benchmarks/STEM.* instead, so that a partial
table does not replace the full one.
"""
from __future__ import annotations

import json
import re
import shutil
import statistics
import subprocess
import tarfile
import io
from pathlib import Path

import numpy as np
import yaml

from _common import OUT, ROOT, arguments, interleaved, write

from granmix import config, dump, overlaps, scene

from granmix.engines import lammps

VARIANTS = {                     # name: (dry 0 / wet 1 of the pair, contact_style)
    "dry granular": (0, "granular"),
    "dry hertz/history": (0, "hertz_history"),
    "dry granmix, earlier kernel": (0, "granmix"),
    "dry granmix": (0, "granmix"),
    "wet granular + bridge": (1, "granular"),
    "wet granmix, earlier kernel": (1, "granmix"),
    "wet granmix": (1, "granmix"),
}
EARLIER = "earlier kernel"
REFERENCES = ("dry granmix",)    # every row's "x dry granmix"
EARLIER_REV = "93d0dd1"          # stop 20 (26): kernel 3, the last with one loop for contacts and stretched bridges


def earlier_plugin(rev: str, workdir: Path) -> Path:
    """The plugin of git revision `rev`, built from its own sources with its own flags (before
    stop 16, -O3 alone; since, the host CPU's code generation of plugin.arch_flags)."""
    from granmix.engines.lammps import plugin
    src = Path(workdir) / f"plugin_{rev}"
    shutil.rmtree(src, ignore_errors=True)
    tree = subprocess.run(["git", "-C", str(ROOT), "archive", rev, "granmix/engines/lammps/plugin_src"],
                          capture_output=True, check=True).stdout
    tarfile.open(fileobj=io.BytesIO(tree)).extractall(src)
    builder = subprocess.run(["git", "-C", str(ROOT), "show", f"{rev}:granmix/engines/lammps/plugin.py"],
                             capture_output=True, text=True, check=True).stdout
    arch = plugin.arch_flags() if "def arch_flags" in builder else []
    sources = sorted((src / "granmix/engines/lammps/plugin_src").glob("*.cpp"))
    return plugin.compile_sources(sources, src / "granmix_bridge.so", arch=arch)


def deck_dir(work: str | Path, pair: str, n: int, variant: str) -> Path:
    """Where a variant's deck of a pair at size n is written (benchmarks/kernel_profile.py reads it)."""
    return Path(work) / pair.replace("/", "_") / f"n{n}" / re.sub(r"[^a-z]+", "_", variant)


def same_frames(a: Path, b: Path) -> bool:
    """Whether two runs of one deck wrote the same frames, byte for byte (the last repeat's)."""
    return (a / "frames.part").read_bytes() == (b / "frames.part").read_bytes()


def contacts_per_atom(workdir: Path, info: dict) -> float:
    """Touching pairs per atom, the mean of the frames at the start and the end of the timed loop:
    the pair loop's work, which a cohesive bed makes larger than its dry partner's."""
    per_frame = []
    for f in dump.frames(Path(workdir) / "frames.part"):
        pos = np.column_stack([f["x"], f["y"], f["z"]])
        per_frame.append(len(overlaps.overlaps(pos, f["radius"], info["slab_depth"], 1.05 * info["drum_radius"])) / f.n)
    return float(np.mean(per_frame))


def pair_seconds(log: str) -> float:
    """LAMMPS' `Pair` row (average over ranks) of the last run: the pair loop's time."""
    return float(re.findall(r"^Pair\s*\|\s*[0-9.eE+-]+\s*\|\s*([0-9.eE+-]+)", log, re.M)[-1])


def bridges_per_atom(log: str, n: int) -> float | None:
    """Mean of the thermo column c_bridges[1] (bridges held: at contact and stretched) over the
    last run's thermo lines, per atom; None for a dry deck."""
    last = log[:log.rindex("Loop time of")]
    head = last[last.rindex("Step"):].splitlines()
    cols = head[0].split()
    if "c_bridges[1]" not in cols:
        return None
    k = cols.index("c_bridges[1]")
    return statistics.mean(float(line.split()[k]) for line in head[1:] if line.strip()) / n


def prepare(raw: dict, n: int, variant: str, steps: int, settle: float, workdir: Path, pair,
            earlier: Path) -> dict:
    k, style = VARIANTS[variant]
    r = json.loads(json.dumps(raw))
    r["profiles"]["bench"] = r["profiles"]["default"] | {
        "min_particles": n, "drum_diameter_in_large_d": 8, "affordable_particles": 0, "capillary": "bridge",
        "settle_s": settle, "contact_style": style, "replicates": 1}
    cfg = config.parse(r, "bench")
    s = scene.derive(cfg, pair[k])
    s.rotate_steps = steps
    s.dump_every = steps                       # one frame at the start and the end
    info = lammps.write(s, workdir) | {"steps": steps, "slab_depth": s.slab_depth, "drum_radius": s.drum_radius}
    if variant.endswith(EARLIER):              # the deck loads the copy beside it
        shutil.copy(earlier, Path(workdir) / "granmix_bridge.so")
    return info


def main() -> None:
    ap = arguments("contact_kernel")
    ap.add_argument("--sizes", type=int, nargs="+", default=[2000, 8000])
    ap.add_argument("--pairs", nargs="+", default=["4c/4i", "4a/4d"])
    ap.add_argument("--earlier", default=EARLIER_REV, help="git revision of the earlier kernel")
    ap.add_argument("--variants", nargs="+", choices=list(VARIANTS), help="run only these (and the references)")
    ap.add_argument("--stem", default="contact_kernel", help="docs/benchmarks/STEM.{csv,md,png}")
    args = ap.parse_args()
    chosen = [v for v in VARIANTS if not args.variants or v in args.variants or v in REFERENCES]
    earlier = earlier_plugin(args.earlier, Path(args.work))
    raw = yaml.load((ROOT / "config.yaml").read_text(), Loader=config._Loader)
    rows = []
    for pair in args.pairs:
        dry_case, wet_case = pair.split("/")
        for n in args.sizes:
            prepared = {}
            for v in chosen:
                d = deck_dir(args.work, pair, n, v)
                prepared[v] = (d, prepare(raw, n, v, args.steps, args.settle, d, (dry_case, wet_case), earlier))
            shares: dict = {}
            times = interleaved({v: d for v, (d, _) in prepared.items()}, args.repeats, f"{pair} N={n}", shares=shares)
            ref = (statistics.median(times["dry granular"]) / prepared["dry granular"][1]["n_particles"]
                   if "dry granular" in times else None)
            new_dry = statistics.median(times["dry granmix"]) / prepared["dry granmix"][1]["n_particles"]
            # each variant's work, read once from its last repeat: contacts from its frames, the
            # Pair time and bridges from its log
            logs = {v: (d / lammps.LOG).read_text() for v, (d, _) in prepared.items()}
            contacts = {v: contacts_per_atom(d, info) for v, (d, info) in prepared.items()}
            pair_s = {v: pair_seconds(log) for v, log in logs.items()}
            for v, (d, info) in prepared.items():
                t = statistics.median(times[v])
                twin = f"{v}, {EARLIER}"
                same = same_frames(d, prepared[twin][0]) if twin in prepared else ""
                per = t / info["n_particles"]
                rows.append({"pair": pair, "N_target": n, "variant": v, "n_particles": info["n_particles"],
                             "steps": args.steps, "loop_s_median": round(t, 4),
                             "loop_s_all": " ".join(f"{x:.3f}" for x in times[v]),
                             "spread_pct": round(100 * (max(times[v]) - min(times[v])) / t, 1),
                             "us_per_atom_step": round(t / (info["n_particles"] * args.steps) * 1e6, 4),
                             "x_dry_granular": round(per / ref, 3) if ref else None,
                             "x_dry_granmix": round(per / new_dry, 3),
                             "frames_identical_to_earlier": same,
                             "contacts_per_atom": round(contacts[v], 3),
                             "bridges_per_atom": (round(b, 3) if (b := bridges_per_atom(logs[v], info["n_particles"]))
                                                  is not None else None),
                             "pair_x_dry_granmix": round(pair_s[v] / pair_s["dry granmix"], 3),
                             "pair_x_dry_granmix_per_contact": round(pair_s[v] / pair_s["dry granmix"]
                                                                     * contacts["dry granmix"] / contacts[v], 3),
                             "cpu_share_min": round(min(shares[v]), 3) if shares.get(v) else None})
                print(rows[-1])
    write(rows, args.stem,
          f"Serial cost per step of the rotating drum, median of {args.repeats} interleaved runs of "
          f"{args.steps} steps (LAMMPS loop time) and their spread, only `contact_style` changed, "
          "and, in the `earlier kernel` rows, the plugin built from the sources and flags of "
          f"{args.earlier} in place of this checkout's, `benchmarks/contact_kernel.py`. `same frames`: "
          "whether this kernel's run wrote the earlier kernel's frames byte for byte. `contacts`: touching "
          "pairs per atom, the mean of the frames at the start and the end of the timed loop (a cohesive "
          "bed holds more than its dry partner); `bridges`: bridges held per atom (at contact and "
          "stretched), the mean of the loop's thermo lines; `pair x dry`: LAMMPS' Pair time of the last repeat over the dry "
          "granmix run's, and `per contact` that divided by the ratio of contacts (the pair loop's cost at "
          "the dry bed's contacts, the stretched bridges included). `CPU share`: the "
          "least share of its core any repeat had over its loops (LAMMPS's % CPU use): below about 0.95 "
          "something else ran beside it.",
          ["pair", "N", "variant", "us / atom-step", "spread %", "x dry granular", "x dry granmix", "contacts",
           "bridges", "pair x dry", "per contact", "same frames", "CPU share"],
          lambda r: f"| {r['pair']} | {r['n_particles']} | {r['variant']} | {r['us_per_atom_step']:.3f} | "
                    f"{r['spread_pct']:.1f} | {'' if r['x_dry_granular'] is None else format(r['x_dry_granular'], '.2f')} | "
                    f"{r['x_dry_granmix']:.2f} | {r['contacts_per_atom']:.2f} | "
                    f"{'' if r['bridges_per_atom'] is None else format(r['bridges_per_atom'], '.2f')} | "
                    f"{r['pair_x_dry_granmix']:.2f} | {r['pair_x_dry_granmix_per_contact']:.2f} | "
                    f"{({True: 'yes', False: 'NO'}).get(r['frames_identical_to_earlier'], '')} | "
                    f"{'' if r['cpu_share_min'] is None else format(r['cpu_share_min'], '.2f')} |")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 3.8))
    groups = [(p, n) for p in args.pairs for n in args.sizes]
    width = 0.8 / len(chosen)
    for k, v in enumerate(chosen):
        vals = [next(r["us_per_atom_step"] for r in rows if (r["pair"], r["N_target"]) == g and r["variant"] == v)
                for g in groups]
        ax.bar([i + k * width for i in range(len(groups))], vals, width, label=v)
    ax.axhline(0.22, color="k", ls="--", lw=1, label="#12 dry target 0.22 us")
    ax.set_xticks([i + width * (len(chosen) - 1) / 2 for i in range(len(groups))],
                  [f"{p}\nN ~ {n}" for p, n in groups])
    ax.set_ylabel("us per atom-step (serial)")
    ax.legend(frameon=False, fontsize=7)
    fig.tight_layout()
    fig.savefig(OUT / f"{args.stem}.png", dpi=120)


if __name__ == "__main__":
    main()
