"""The tail of the bed-load overlap: every kept run's largest overlap over its load overlap.

granmix/stiffness.py predicts how far a bed's own load presses its smallest particles into
each other (one large particle's share of the pressure at the drum bottom, plus the
strongest bridge, through one contact of two of the smallest particles). A run's largest
overlap over all its frames is a multiple of that; this script measures the multiple on the
kept runs whose scene today's config still derives (the `default` and `long_bond` trees, the
accuracy study's points: size ratios 1 to 1.9, dry and wet, E 0.3-2 MPa; and overnight's finished
4:1 runs at 3.7 MPa, docs/results/overnight_4a4d; a kept scene.json is checked against today's),
plus overnight's wet 4d at 1 MPa (two partial runs: their frames' largest overlap,
docs/results/overlaps_4d_1MPa), and writes
docs/benchmarks/overlap_calibration.{csv,md}. stiffness.TAIL_TYPICAL is their median and
TAIL_ENVELOPE their largest, rounded up (tests/test_stiffness.py holds them to this csv).
Overlaps only: no IS, no verdict is read.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/overlap_calibration.py
"""
from __future__ import annotations

import csv
import json
import statistics

import yaml

from _common import CONFIG, ROOT, write
from granmix import accuracy, config, scene, stiffness

TREES = ROOT / "docs" / "results"
# the 4:1 bed, the one of that size ratio measured: overnight's wet 4d at 1 MPa, killed or stopped
# by the guard before its end (no is.json), its frames' largest overlaps per frame kept instead
PARTIAL = {"overlaps_4d_1MPa": (("4d_seed1_frames.csv", "4d"), ("4d_seed2_before_trip.csv", "4d+r2"))}
# kept trees of whole profiles: <tree>/sims/<profile>/lammps/<run>/is.json
PROFILE_TREES = {"default": "default", "long_bond_k4": "long_bond", "overnight_4a4d": "overnight"}
STUDY_TREE = "accuracy"             # <tree>/<point>/sims/<run>/is.json, points of accuracy.points


def _kept_run(cfg, isj):
    """(run, contacts, E) of a kept run; its kept scene.json, where there is one, must be the
    scene today's config derives."""
    run = isj.parent.name
    contacts = json.loads(isj.read_text()).get("contacts") or {}
    e, _ = scene.youngs_modulus(cfg, cfg.cases[run.split("+")[0]])
    kept = isj.parent / "scene.json"
    if kept.is_file():
        scn, now = json.loads(kept.read_text()), scene.derive(cfg, run)
        if (scn["youngs_modulus"], scn["drum_radius"], scn.get("gamma")) != (e, now.drum_radius, now.gamma):
            raise SystemExit(f"{kept}: not the scene today's config derives; pin its profile here")
    return run, contacts, e


def _partial_run(tree, name, run):
    """(run, contacts, E) of a partial run: the largest overlap of its kept frames, its scene's E."""
    with open(TREES / tree / name) as fh:
        frames = list(csv.DictReader(fh))
    largest = max(max(float(f[k]) for k in ("max_11", "max_12", "max_22")) for f in frames)
    e = json.loads((TREES / tree / "4d_seed2_scene.json").read_text())["youngs_modulus"]
    return run, {"max_overlap": largest, "p99_overlap": float("nan"), "frames_sampled": len(frames)}, e


def rows() -> list[dict]:
    raw = yaml.load(CONFIG.read_text(), Loader=config._Loader)
    measured = []                                   # (tree, point, cfg, (run, contacts, E))
    for tree, prof in PROFILE_TREES.items():
        cfg = config.parse(raw, prof)
        for isj in sorted((TREES / tree / "sims" / prof / "lammps").glob("*/is.json")):
            measured.append((tree, prof, cfg, _kept_run(cfg, isj)))
    for name, pt in accuracy.points(raw, config.parse(raw, "default")).items():
        for isj in sorted((TREES / STUDY_TREE / name / "sims").glob("*/is.json")):
            measured.append((STUDY_TREE, name, pt.cfg, _kept_run(pt.cfg, isj)))
    overnight = config.parse(raw, "overnight")
    for tree, files in PARTIAL.items():
        for name, run in files:
            measured.append((tree, "overnight at 1 MPa", overnight, _partial_run(tree, name, run)))
    out = []
    for tree, point, cfg, (run, contacts, e) in measured:
        if "max_overlap" not in contacts:
            continue
        case = cfg.cases[run.split("+")[0]]
        x = scene.load_overlap(cfg, case, e)
        r = [p.radius for p in case.particles]
        out.append({"tree": tree, "point": point, "run": run, "size_ratio": round(max(r) / min(r), 3),
                    "wet": case.wet, "youngs_modulus_Pa": e, "load_overlap": round(x, 5),
                    "max_overlap": round(contacts["max_overlap"], 4),
                    "p99_overlap": round(contacts["p99_overlap"], 4),
                    "frames": contacts["frames_sampled"], "tail": round(contacts["max_overlap"] / x, 3)})
    return out


def main() -> None:
    rs = rows()
    tails = [r["tail"] for r in rs]
    med, top = statistics.median(tails), max(tails)
    worst = max(rs, key=lambda r: r["tail"])
    intro = ("# The bed-load overlap's tail\n\n"
             "Every kept run's largest overlap (over the smaller radius, all frames; is.json `contacts`) over "
             "its load overlap (granmix/stiffness.py: one large particle's share of the bed pressure at the drum "
             "bottom and the bridges on its path, carried by one contact of two of the smallest particles, Hertz). "
             f"{len(rs)} runs, size ratios {min(r['size_ratio'] for r in rs):g}-{max(r['size_ratio'] for r in rs):g}, "
             f"E {min(r['youngs_modulus_Pa'] for r in rs):.2g}-{max(r['youngs_modulus_Pa'] for r in rs):.2g} Pa.\n\n"
             f"Tail: median **{med:.2f}** (stiffness.TAIL_TYPICAL = {stiffness.TAIL_TYPICAL:g}), largest "
             f"**{top:.2f}** ({worst['tree']} {worst['point']} {worst['run']}; stiffness.TAIL_ENVELOPE = "
             f"{stiffness.TAIL_ENVELOPE:g}), smallest {min(tails):.2f}. A scene whose load overlap x the median "
             "exceeds the overlap guard is refused; youngs_modulus_rule bed_load stiffens a case until load "
             "overlap x the largest tail is at the guard.\n\n"
             "By size ratio (dry / wet: runs, median, largest): "
             + "; ".join(f"{ratio:g}: " + ", ".join(
                 f"{'wet' if w else 'dry'} {len(t)}, {statistics.median(t):.2f}, {max(t):.2f}"
                 for w in (False, True) if (t := [r["tail"] for r in rs if r["size_ratio"] == ratio and r["wet"] == w]))
                 for ratio in sorted({r["size_ratio"] for r in rs}))
             + ". The tail falls with the size ratio. The 4:1 bed: its wet 4d's two partial runs at 1 MPa (2.0-2.1; "
             "at 3.7 MPa its seed 2 reached 2.9 by 1.95 revolutions, `overlaps_4d_1MPa`) and overnight's dry 4a at "
             "3.7 MPa over its whole 5 revolutions (1.17, `overnight_4a4d`).\n\n"
             "Regenerate: `PYTHONPATH=$PWD .venv/bin/python benchmarks/overlap_calibration.py`.")
    header = ["tree", "point", "run", "size ratio", "wet", "E (Pa)", "load overlap", "largest overlap", "p99", "tail"]
    write(rs, "overlap_calibration", intro, header,
          lambda r: (f"| {r['tree']} | {r['point']} | {r['run']} | {r['size_ratio']:g} | {'wet' if r['wet'] else 'dry'} "
                     f"| {r['youngs_modulus_Pa']:.2g} | {r['load_overlap']:.4f} | {r['max_overlap']:.3f} "
                     f"| {r['p99_overlap']:.3f} | {r['tail']:.2f} |"))
    print(f"{len(rs)} runs: tail median {med:.3f}, largest {top:.3f}, smallest {min(tails):.3f}")


if __name__ == "__main__":
    main()
