"""Is "slumping" the bed's motion? Rerun a finished run from its final restart for one
revolution at 400 frames per revolution, and read every frame's surface angle (flow.surface_angle)
and flowing fraction (flow.flowing_fraction). Writes series.csv and series.png here.

    PYTHONPATH=/work/main .venv/bin/python docs/results/regime_check/regime_check.py RUN_DIR...

RUN_DIR: a finished simulation folder (final.restart, resume.lammps, granmix_bridge.so).
The engine runs in /tmp/regime_check/<run>; nothing of the run folder is changed."""
from __future__ import annotations

import csv
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np

from granmix import dump, flow
from granmix.engines import lammps

HERE = Path(__file__).resolve().parent
FRAMES = 400


def rerun(run_dir: Path) -> tuple[Path, float, float]:
    """One more revolution from final.restart, FRAMES frames; returns (frames, R, omega)."""
    work = Path("/tmp/regime_check") / run_dir.name
    work.mkdir(parents=True, exist_ok=True)
    for f in ("final.restart", "granmix_bridge.so"):
        shutil.copy(run_dir / f, work / f)
    deck = (run_dir / "resume.lammps").read_text()
    spr = [int(a) / float(b) for a, b in re.findall(r"then (\d+) steps = ([\d.]+) revolutions",
                                                    (run_dir / "in.lammps").read_text())][0]
    every = round(spr / FRAMES)
    deck = re.sub(r"^dump( +)frames all custom \d+ frames.part", rf"dump\1frames all custom {every} frames.part",
                  deck, flags=re.M)
    deck = re.sub(r"^(restart|write_restart) .*$", "", deck, flags=re.M)
    deck = re.sub(r"^run( +)\d+ upto", rf"run\g<1>{every * FRAMES}", deck, flags=re.M)
    deck = deck.replace("units yes append yes", "units yes")
    (work / "in.hf").write_text(deck)
    if (work / "frames.part").exists():
        (work / "frames.part").unlink()
    lmp, _ = lammps.paths()
    subprocess.run([str(lmp), "-in", "in.hf", "-var", "checkpoint", "final.restart", "-log", "log.hf", "-screen", "none"],
                   cwd=work, env=lammps.environment(), check=True)
    m = re.search(r"granmix/drum ([\d.e+-]+) .* rotate ([\d.e+-]+)", deck)
    return work / "frames.part", float(m.group(1)), float(m.group(2))


def main(run_dirs: list[str]) -> None:
    rows = []
    for rd in map(Path, run_dirs):
        frames, R, omega = rerun(rd)
        for k, f in enumerate(dump.frames(frames)):
            rows.append({"run": rd.name, "frame": k, "revolution": k / FRAMES,
                         "surface_angle_deg": flow.surface_angle(f["x"], f["y"], f["radius"], R),
                         "flowing_fraction": flow.flowing_fraction(f["x"], f["y"], f["vx"], f["vy"], f["radius"], omega)})
    with (HERE / "series.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    from granmix.report import figure
    runs = list(dict.fromkeys(r["run"] for r in rows))
    fig, axes = figure(figsize=(7.0, 1.8 * len(runs)), nrows=len(runs), sharex=True)
    for ax, run in zip(np.atleast_1d(axes), runs):
        sel = [r for r in rows if r["run"] == run]
        rev = [r["revolution"] for r in sel]
        ax.plot(rev, [r["surface_angle_deg"] for r in sel], color="C0", lw=0.8)
        ax.set_ylabel(f"{run}\nangle (deg)", fontsize=7, color="C0")
        ax2 = ax.twinx()
        ax2.plot(rev, [100 * r["flowing_fraction"] for r in sel], color="C3", lw=0.8)
        ax2.set_ylabel("flowing %", fontsize=7, color="C3")
        rest = np.mean([r["flowing_fraction"] < flow.REST_FLOWING for r in sel])
        ax.set_title(f"{run}: rest fraction {rest:.2f}", fontsize=8)
    np.atleast_1d(axes)[-1].set_xlabel("revolutions after the run's end")
    fig.tight_layout()
    fig.savefig(HERE / "series.png", dpi=110)
    for run in runs:
        sel = [r for r in rows if r["run"] == run]
        a = np.array([r["surface_angle_deg"] for r in sel])
        fl = np.array([r["flowing_fraction"] for r in sel])
        print(f"{run}: angle {a.mean():.1f}, 10-90 % range {np.subtract(*np.percentile(a, [90, 10])):.1f} deg; "
              f"flowing min {fl.min():.3f}, median {np.median(fl):.3f}; rest fraction {np.mean(fl < flow.REST_FLOWING):.2f}")


if __name__ == "__main__":
    main(sys.argv[1:])
