"""Where the pair loop's time goes (#12's "what perf says"): `perf record` of the dry and the wet
deck that benchmarks/contact_kernel.py prepared (run it first), each with this checkout's plugin
rebuilt with debug line tables (-g; the same code otherwise), and the samples of
PairGranmixContact::compute summed by pass of the loop (the source's `// pass 1/2/3` comments
mark them; the contact law's header counts to pass 2, where it is called). Shares are of all
samples of the run, settling included. Writes docs/benchmarks/STEM.txt. Run on an otherwise idle
machine (nothing else simulating); needs `perf`:

    .venv/bin/python benchmarks/kernel_profile.py [--pair 4c/4i] [--n 8000] [--stem kernel_profile]
"""
from __future__ import annotations

import argparse
import re
import shutil
import subprocess
from pathlib import Path

from _common import OUT, ROOT
from contact_kernel import deck_dir

from granmix.engines import lammps
from granmix.engines.lammps import plugin

SOURCE = plugin.SOURCE_DIR / "pair_granmix_contact.cpp"
COMPUTE = "LAMMPS_NS::PairGranmixContact::compute"
HEADER_PART = {"granmix_hertz_mindlin.h": "pass 2", "granmix_bridge_law.h": "bridge law (closed forms)"}


def regions(source: str) -> list[tuple[int, str]]:
    """(first line, name) of each part of compute, in line order: the atom-row copy, the passes
    and the bridge force the passes call."""
    marks = [(r"^void PairGranmixContact::compute", "setup"), (r"^\s*// an atom's position and radius", "xr copy"),
             (r"^\s*// pass 1", "pass 1"), (r"^\s*auto bridge_force", "bridge force"),
             (r"^\s*// pass 2", "pass 2"), (r"^\s*// pass 3", "pass 3"), (r"^\s*pvector\[0\] = ", "tallies")]
    lines = source.splitlines()
    out = []
    for pattern, name in marks:
        hits = [k + 1 for k, text in enumerate(lines) if re.search(pattern, text)]
        if len(hits) != 1:
            raise SystemExit(f"kernel_profile: {SOURCE.name} has {len(hits)} lines matching {pattern!r}")
        out.append((hits[0], name))
    return sorted(out)


def part_of(file: str, line: int, marks: list[tuple[int, str]]) -> str:
    if file in HEADER_PART:
        return HEADER_PART[file]
    if file != SOURCE.name:
        return file
    name = "before compute"
    for first, part in marks:
        if line >= first:
            name = part
    return name


def profile(deck_dir: Path, work: Path, so: Path) -> tuple[str, list[str], dict[str, float]]:
    """LAMMPS' timing rows of the timed run, the top symbols, and compute's samples by part."""
    shutil.rmtree(work, ignore_errors=True)
    work.mkdir(parents=True)
    for name in ("in.lammps", "data.init"):
        shutil.copy(deck_dir / name, work / name)
    shutil.copy(so, work / "granmix_bridge.so")
    lmp, _ = lammps.paths()
    subprocess.run(["perf", "record", "-F", "1999", "-o", "perf.data", str(lmp), "-in", "in.lammps",
                    "-log", lammps.LOG, "-screen", "none", "-nocite"],
                   cwd=work, env=lammps.environment(), check=True, capture_output=True)
    log = (work / lammps.LOG).read_text()
    timing = log[log.rindex("Loop time of"):]
    timing = "\n".join(line for line in timing.splitlines()[:16]
                       if line.startswith(("Loop time", "Section", "Pair", "Neigh", "Comm", "Modify", "Other")))

    def report(*args) -> list[str]:
        out = subprocess.run(["perf", "report", "-i", "perf.data", "--stdio", *args], cwd=work,
                             capture_output=True, text=True, check=True).stdout
        return [line for line in out.splitlines() if line.strip() and not line.startswith("#")]

    symbols = report("--sort", "dso,sym")[:12]
    marks = regions(SOURCE.read_text())
    parts: dict[str, float] = {}
    for line in report("--sort", "srcline", "--symbols", COMPUTE):
        m = re.match(r"\s*([0-9.]+)%\s+(\S+):(\d+)", line)
        if m:
            part = part_of(m[2], int(m[3]), marks)
            parts[part] = parts.get(part, 0.0) + float(m[1])
    return timing, symbols, parts


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pair", default="4c/4i")
    ap.add_argument("--n", type=int, default=8000, help="the N of contact_kernel.py's decks to profile")
    ap.add_argument("--decks", default=str(ROOT / "results" / "benchmarks" / "contact_kernel"),
                    help="contact_kernel.py's --work")
    ap.add_argument("--work", default=str(ROOT / "results" / "benchmarks" / "kernel_profile"))
    ap.add_argument("--stem", default="kernel_profile")
    args = ap.parse_args()
    if not shutil.which("perf"):
        raise SystemExit("kernel_profile: needs perf (linux-perf)")
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    so = plugin.compile_sources(plugin.SOURCES, work / "granmix_bridge_g.so", arch=plugin.arch_flags() + ["-g"])
    text = [f"# perf record -F 1999 of contact_kernel.py's serial {args.pair} decks (N ~ {args.n}), "
            f"{plugin.KERNEL}, this checkout's plugin built with -g (benchmarks/kernel_profile.py).",
            "# Shares are of all samples of the run, settling included; LAMMPS' own breakdown is of the "
            "timed (rotating) run only."]
    for variant in ("dry granmix", "wet granmix"):
        deck = deck_dir(args.decks, args.pair, args.n, variant)
        if not (deck / "in.lammps").exists():
            raise SystemExit(f"kernel_profile: {deck} has no deck: run benchmarks/contact_kernel.py first")
        timing, symbols, parts = profile(deck, work / deck.name, so)
        text += ["", f"== {deck.name}: LAMMPS' breakdown of the timed run", timing,
                 f"== {deck.name}: share of samples by symbol (top {len(symbols)})", *symbols,
                 f"== {deck.name}: {COMPUTE}'s samples by part of the loop (share of all samples)"]
        text += [f"  {share:6.2f}%  {part}" for part, share in sorted(parts.items(), key=lambda kv: -kv[1])]
        print("\n".join(text[-len(parts) - 1:]))
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / f"{args.stem}.txt").write_text("\n".join(text) + "\n")


if __name__ == "__main__":
    main()
