"""Where a bed overlaps most, frame by frame: the diagnosis behind an overlap guard's trip.

For each frame of a LAMMPS dump (frames.part, dump.txt.gz, or any `dump custom` with id, type,
radius, x, y, z, vx, vy, vz): the largest overlap over the smaller radius per type pair, the
guard's own measure for type 1 ((2 r_min - d_min) / r_min, as the deck computes it), and the
worst pair's place and motion (distance from the axis over the drum radius, angle, how radial
the pair is, their normal relative speed, their contact counts). A static load shows as a
radial pair against the wall at the bottom with a relative speed near zero; a collision as a
pair closing fast.

    PYTHONPATH=$PWD .venv/bin/python benchmarks/overlap_frames.py results/sims/P/lammps/4d/frames.part \\
        results/sims/P/lammps/4d/scene.json --out docs/results/X/frames.csv
"""
from __future__ import annotations

import argparse
import csv
import json
import math
from pathlib import Path

import numpy as np

import _common  # noqa: F401  (puts the checkout's granmix on the path)
from granmix import dump, overlaps


def frame_row(fr, slab: float, drum_radius: float, r_min1: float, period: float | None) -> dict:
    pos = np.stack([fr["x"], fr["y"], fr["z"]], 1)
    vel = np.stack([fr["vx"], fr["vy"], fr["vz"]], 1)
    rad, typ = fr["radius"], fr["type"].astype(int)
    i, j, d, dist = overlaps.near_pairs(pos, rad, slab, 1.05 * drum_radius)      # as measure reads a frame
    gap = dist - rad[i] - rad[j]
    ov = -gap / np.minimum(rad[i], rad[j])
    row = {"step": fr.step, "revolutions": round(fr.time / period, 4) if period and fr.time is not None else ""}
    for a, b in ((1, 1), (1, 2), (2, 2)):
        m = ((typ[i] == a) & (typ[j] == b)) | ((typ[i] == b) & (typ[j] == a))
        o = ov[m & (gap < 0)]
        row[f"max_{a}{b}"] = round(float(o.max()), 4) if o.size else 0.0
        row[f"over_0.2_{a}{b}"] = int((o > 0.2).sum())
    ones = (typ[i] == 1) & (typ[j] == 1)
    row["guard_type1"] = round(float(np.max((2 * r_min1 - dist[ones]) / r_min1)), 4) if ones.any() else 0.0
    k = int(np.argmax(ov))
    a, b = i[k], j[k]
    mid = 0.5 * (pos[a] + pos[b])
    r_mid = math.hypot(mid[0], mid[1])
    radial = np.array([mid[0], mid[1], 0.0]) / r_mid
    touching = gap < 0
    row.update({"worst": round(float(ov[k]), 4), "worst_types": f"{typ[a]}{typ[b]}",
                "worst_r_over_R": round(r_mid / drum_radius, 4),
                "worst_angle_deg": round(math.degrees(math.atan2(mid[1], mid[0])), 1),
                "worst_cos_radial": round(abs(float(d[k] @ radial)) / dist[k], 3),
                "worst_closing_m_s": round(float(-(vel[b] - vel[a]) @ d[k] / dist[k]), 4),
                "worst_contacts": f"{int(((i == a) | (j == a))[touching].sum())},{int(((i == b) | (j == b))[touching].sum())}"})
    return row


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("frames")
    ap.add_argument("scene", help="the run's scene.json (slab, drum radius, smallest radius, timing)")
    ap.add_argument("--out", required=True)
    ap.add_argument("--settle", action="store_true", help="revolutions from t = 0 (else from the end of settling)")
    args = ap.parse_args()
    sc = json.loads(Path(args.scene).read_text())
    period = 2 * math.pi / sc["omega"]
    t0 = 0.0 if args.settle else sc["settle_steps"] * sc["timestep"]
    rows = []
    for fr in dump.frames(args.frames):
        if fr.time is not None:
            fr.time = fr.time - t0
        rows.append(frame_row(fr, sc["slab_depth"], sc["drum_radius"], sc["radius_min"][0], period))
        print(rows[-1]["step"], rows[-1]["worst"], flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    with open(args.out, "w", newline="") as fh:
        w = csv.DictWriter(fh, list(rows[0]))
        w.writeheader()
        w.writerows(rows)


if __name__ == "__main__":
    main()
