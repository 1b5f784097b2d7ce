"""Peak memory of `measure` on a dump ten times the default's size (#14: dumps that scale).

From a finished run folder (scene.json, run.json, dump.txt.gz), writes a folder whose dump holds
its frames ten times over (steps renumbered, rotate_steps scaled to match), then runs
`pipeline.measure` on the original and on the 10x folder, each in a fresh interpreter, and
reports their peak RSS next to that of the imports alone. Writes docs/benchmarks/
measure_memory.md. Run with the code whose memory you want (a worktree of an older commit
gives its "before"):

    .venv/bin/python benchmarks/measure_memory.py RUN_FOLDER [--work DIR]
"""
from __future__ import annotations

import argparse
import gzip
import json
import subprocess
import sys
from pathlib import Path

from _common import OUT, ROOT

from granmix import dump, pipeline

PEAK = """import sys
sys.path.insert(0, sys.argv[1])
from granmix import config, pipeline
cfg = config.load(sys.argv[1] + "/config.yaml", "default")
if sys.argv[2] != "-":
    pipeline.measure(cfg, sys.argv[2], sys.argv[3])
# VmHWM: this process image's own peak (ru_maxrss would carry the forking parent's over exec)
print(next(int(line.split()[1]) for line in open("/proc/self/status") if line.startswith("VmHWM")) / 1e3)
"""


def tenfold(src: Path, dst: Path, k: int = 10) -> tuple[float, float]:
    """The 10x folder; (its dump's size uncompressed, compressed) in MB."""
    dst.mkdir(parents=True, exist_ok=True)
    scene = json.loads((src / "scene.json").read_text())
    with gzip.open(src / pipeline.DUMP, "rt") as fh:
        blocks = list(dump.blocks_by_step(fh.read()).values())
    n, de, first = len(blocks), scene["dump_every"], scene["settle_steps"]
    scene["rotate_steps"] = (k * n - 1) * de
    scene["revolutions"] *= k
    size = 0
    with gzip.open(dst / pipeline.DUMP, "wt", compresslevel=6) as fh:
        for j in range(k * n):
            items, body = blocks[j % n].split("ITEM: TIMESTEP\n", 1)
            text = items + f"ITEM: TIMESTEP\n{first + j * de}\n" + body.split("\n", 1)[1]
            size += len(text)
            fh.write(text)
    (dst / "scene.json").write_text(json.dumps(scene))
    (dst / "run.json").write_text((src / "run.json").read_text())
    return size / 1e6, (dst / pipeline.DUMP).stat().st_size / 1e6


def peak(folder: str, out: Path) -> float:
    proc = subprocess.run([sys.executable, "-c", PEAK, str(ROOT), folder, str(out)], capture_output=True,
                          text=True, check=True)
    return float(proc.stdout.split()[-1])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("run", type=Path)
    ap.add_argument("--work", type=Path, default=ROOT / "results" / "benchmarks" / "measure_memory")
    args = ap.parse_args()
    big, big_gz = tenfold(args.run, args.work / "tenfold")
    with gzip.open(args.run / pipeline.DUMP, "rb") as fh:
        small = sum(len(chunk) for chunk in iter(lambda: fh.read(1 << 20), b"")) / 1e6
    small_gz = (args.run / pipeline.DUMP).stat().st_size / 1e6
    base = peak("-", args.work / "none.json")
    one = peak(str(args.run), args.work / "one.json")
    ten = peak(str(args.work / "tenfold"), args.work / "ten.json")
    text = (f"# Peak memory of `measure`\n\nRun folder `{args.run}`; peak RSS of a fresh interpreter "
            f"(VmHWM), code of this checkout.\n\n| what | dump (text) | dump.txt.gz | peak RSS |\n"
            f"|---|---|---|---|\n| imports only | - | - | {base:.0f} MB |\n"
            f"| measure, the run's dump | {small:.1f} MB | {small_gz:.1f} MB | {one:.0f} MB |\n"
            f"| measure, 10x the frames | {big:.1f} MB | {big_gz:.1f} MB | {ten:.0f} MB |\n")
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "measure_memory.md").write_text(text)
    print(text)


if __name__ == "__main__":
    main()
