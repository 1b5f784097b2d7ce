"""What the benchmark scripts share: command line, LAMMPS loop time, csv + markdown output."""
from __future__ import annotations

import argparse
import csv
import functools
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "benchmarks"
sys.path.insert(0, str(ROOT))          # the checkout's granmix, wherever the script is run from


def arguments(work: str, steps: int = 3000, settle: float | None = 0.15) -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--steps", type=int, default=steps)
    if settle is not None:
        ap.add_argument("--settle", type=float, default=settle, help="settling time before the timed run (s)")
    ap.add_argument("--work", default=str(ROOT / "results" / "benchmarks" / work))
    return ap


def loop_time(log: str) -> float:
    """Wall time of the last run of a LAMMPS-family log (the timed, rotating one)."""
    from granmix import engines
    return engines.last_loop_s(log)


def interleaved(decks: dict, repeats: int, label: str, engine_of: dict | None = None,
                shares: dict | None = None) -> dict[str, list[float]]:
    """Loop time of each {name: run folder holding the engine's fresh deck}, `repeats` rounds of
    every deck in turn, so that the machine's noise hits them alike. engine_of: {name: engine
    name} for decks not of LAMMPS. shares: filled with each run's CPU share of its core over
    its loops (engines.loop_cpu; LAMMPS only), the check that nothing else ran beside it."""
    from granmix import engines
    times = {v: [] for v in decks}
    for _ in range(repeats):
        for v, d in decks.items():
            eng = engines.get((engine_of or {}).get(v, "lammps"))
            eng.run(d / eng.FRESH_DECK, d, label=f"benchmark {v} {label}")
            log = (d / eng.LOG).read_text()
            times[v].append(loop_time(log))
            loops = engines.loop_cpu(log) if shares is not None else None
            if loops:
                shares.setdefault(v, []).append(loops[1] / loops[0])
    return times


# runs kept before run.json named its contact style: pair granular, except these profiles
STYLE_OF_EARLIER_PROFILES = {"kernel_granmix": "granmix"}     # docs/results/kernel (stop 12)
# runs kept before run.json named its drum wall: the turning region (fix wall/gran/region),
# except granmix/contact runs of these trees, made at 03fd05d with fix granmix/drum (stop 13)
DRUM_WALL_TREES = {"drum_wall"}
# granmix/contact runs kept before run.json named its pair-loop generation: the one-pass loop
KERNEL_BEFORE_RECORD = "granmix/contact 1"
CONFIG = ROOT / "config.yaml"


@functools.cache
def _cases() -> dict:
    import yaml
    from granmix import config
    return config.parse(yaml.load(CONFIG.read_text(), Loader=config._Loader), "default").cases


def _radii_of_sim(sim: str) -> list[float]:
    """The two radii (m) of a kept run's case, from config.yaml (Table I's particles do not
    change between stops), for runs kept before run.json recorded them."""
    return [p.radius for p in _cases()[sim].particles]


def kept_run(run_json: Path, tree: str | None = None) -> dict:
    """A kept run's record (run.json) with its contact style, dry/wet (from its is.json when
    kept, else run.json), drum wall, radii and the cost model's estimate in core-seconds
    (granmix/cost.py); `priced` is False for a style, wall or pair-loop generation the model no
    longer describes (granmix/contact on the region wall, before stop 13, or with the one-pass
    loop of stops 11-15: its estimate is today's)."""
    import json
    from granmix import cost, engines
    r = json.loads(run_json.read_text())
    isj = run_json.parent / "is.json"
    wet = json.loads(isj.read_text()).get("capillary") is not None if isj.is_file() else bool(r.get("wet"))
    # run.json names its contact style since stop 12; earlier kept runs were pair granular
    # (contact_style granmix was opt-in) except the profiles named above
    style = r.get("contact_style", STYLE_OF_EARLIER_PROFILES.get(r["profile"], "granular"))
    engine = engines.get(r.get("engine", "lammps").split()[0])
    earlier_wall = "granmix/drum" if style == "granmix" and tree in DRUM_WALL_TREES else "wall/gran/region"
    wall = r.get("drum_wall", earlier_wall)
    radii = r.get("radius_m") or _radii_of_sim(r["sim"])
    kernel = r.get("kernel", KERNEL_BEFORE_RECORD if style == "granmix" else None)
    # granmix/contact's costs are fit from the runs of cost.PRICED_KERNEL (a newer generation is
    # priced from them by the benchmark's ratio, cost.KERNEL_RATIO)
    priced_kernel = cost.PRICED_KERNEL if style == "granmix" else engine.kernel({"contact_style": style})
    priced = wall == engine.drum_wall({"contact_style": style}) and kernel == priced_kernel
    style = r.get("cost_style") or engine.cost_style(style)      # the cost model's row
    try:
        estimated = cost.atom_step_seconds(r["n_particles"], r["steps"], style, wet, radii, kernel=kernel)
    except ValueError:                    # a style the model has no cost for yet (before its fit)
        estimated = float("nan")
    return {"record": r, "contact_style": style, "wet": wet, "drum_wall": wall, "kernel": kernel, "radii": radii,
            "priced": priced, "estimated_s": estimated}


def write(rows: list[dict], stem: str, intro: str, header: list[str], line) -> None:
    """docs/benchmarks/STEM.csv with every column, STEM.md with a table a user can read."""
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / f"{stem}.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    table = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + [line(r) for r in rows]
    (OUT / f"{stem}.md").write_text(intro + "\n\n" + "\n".join(table) + "\n")
