"""Read text `dump custom` files of the LAMMPS family into per-frame arrays.

Files are read a snapshot at a time: `index` scans the snapshot headers (skipping bodies line by
line) and `frames` parses one snapshot after the other, so memory stays one frame whatever the
file's size. A snapshot may start with LAMMPS' `ITEM: UNITS` and `ITEM: TIME` (dump_modify units
yes, time yes). A file whose name ends in .gz is read through gzip (a finished run's dump.txt.gz:
its frames in step order; `write_compressed` makes it). The whole-text functions
(`blocks_by_step`, `parse_text`) remain for small texts."""
from __future__ import annotations

import gzip
import os
import re
import zlib
from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class Frame:
    step: int
    cols: dict[str, np.ndarray]
    time: float | None = None            # simulated seconds (LAMMPS' dump_modify time yes)

    def __getitem__(self, key: str) -> np.ndarray:
        return self.cols[key]

    @property
    def n(self) -> int:
        return len(next(iter(self.cols.values())))


_TRAILING_PREFIX = re.compile(r"(?:ITEM: UNITS\n[^\n]*\n)?(?:ITEM: TIME\n[^\n]*\n)?\Z")


def blocks_by_step(text: str) -> dict[int, str]:
    """Snapshot texts (from their first ITEM line) by step, in step order. A resumed run appends
    frames from its checkpoint on, so a step can occur twice: the later one is kept."""
    by_step: dict[int, str] = {}
    parts = text.split("ITEM: TIMESTEP\n")
    carry = _TRAILING_PREFIX.search(parts[0]).group(0)     # the UNITS/TIME items of the first snapshot
    for body in parts[1:]:
        block = carry + "ITEM: TIMESTEP\n" + body
        carry = _TRAILING_PREFIX.search(block).group(0)    # the next snapshot's items
        by_step[int(body.split("\n", 1)[0])] = block[:len(block) - len(carry)]
    return dict(sorted(by_step.items()))


def parse_text(text: str) -> list[Frame]:
    """Frames in step order, one per step (see blocks_by_step)."""
    return [_frame(b) for b in blocks_by_step(text).values()]


TIMESTEP = b"ITEM: TIMESTEP\n"
PREFIX_ITEMS = (b"ITEM: UNITS\n", b"ITEM: TIME\n")   # before TIMESTEP, each with one value line


def _open(path: str | Path):
    """A dump for binary reading: through gzip when its name ends in .gz."""
    return gzip.open(path, "rb") if str(path).endswith(".gz") else open(path, "rb")


GZIP_DAMAGE = (EOFError, zlib.error, gzip.BadGzipFile)   # a .gz cut short, corrupt, or no gzip at all


def index(path: str | Path) -> tuple[list[tuple[int, int, int]], int]:
    """(step, start, end) offsets of every complete snapshot in file order (in the uncompressed
    text of a .gz), and the offset where the complete part ends (after it: a snapshot a killed
    run cut mid-write, a damaged stretch of a .gz, or nothing)."""
    out: list[tuple[int, int, int]] = []
    try:
        return _index(path, out)
    except GZIP_DAMAGE:
        return out, (out[-1][2] if out else 0)      # the snapshots read whole before the damage


def _index(path, out: list) -> tuple[list[tuple[int, int, int]], int]:
    with _open(path) as fh:
        while True:
            start = fh.tell()
            first = fh.readline()
            if not first:
                return out, start                      # the end of the file
            prefix = []
            while first in PREFIX_ITEMS and len(prefix) < len(PREFIX_ITEMS):
                prefix.append(fh.readline())
                first = fh.readline()
            head = [first] + [fh.readline() for _ in range(8)]
            try:
                if (head[0] != TIMESTEP or not head[8].startswith(b"ITEM: ATOMS") or not head[8].endswith(b"\n")
                        or not all(v.endswith(b"\n") for v in prefix)):
                    raise ValueError
                step, n = int(head[1]), int(head[3])
            except ValueError:
                return out, start
            for _ in range(n):
                if not fh.readline().endswith(b"\n"):  # cut mid-line or short of lines
                    return out, start
            out.append((step, start, fh.tell()))


def latest_per_step(snapshots: list[tuple[int, int, int]]) -> list[tuple[int, int, int]]:
    """One snapshot per step, in step order: a resumed run appends frames from its checkpoint on,
    so a step can occur twice, and the later (the resumed run's) is kept."""
    by_step = {s[0]: s for s in snapshots}
    return [by_step[k] for k in sorted(by_step)]


def steps(path: str | Path) -> list[int]:
    """The steps of a file's frames, as `frames` would give them (one per step, in order)."""
    return [s for s, _, _ in latest_per_step(index(path)[0])]


def _snapshot(fh, start: int, end: int) -> Frame:
    """The frame of the bytes start..end of an open dump (one snapshot of `index`)."""
    fh.seek(start)           # in step order: forward, so a gzip stream is read once
    return _frame(fh.read(end - start).decode())


def frames(path: str | Path, snapshots: list[tuple[int, int, int]] | None = None):
    """The frames of a file one at a time (one per step, in step order), bounded memory;
    `snapshots`: its index(path)[0] when the caller has it already (a .gz is read once less)."""
    with _open(path) as fh:
        for _, start, end in latest_per_step(index(path)[0] if snapshots is None else snapshots):
            yield _snapshot(fh, start, end)


def last_frame(path: str | Path) -> Frame:
    snaps = latest_per_step(index(path)[0])
    if not snaps:
        raise ValueError(f"{path}: no complete frame")
    with _open(path) as fh:
        return _snapshot(fh, *snaps[-1][1:])


def copy_frames(src: str | Path, dst_fh) -> list[int]:
    """Write src's frames (one per step, in step order) to an open binary file; their steps.
    The text is copied byte for byte (a .gz source is decompressed)."""
    snaps = latest_per_step(index(src)[0])
    with _open(src) as fh:
        for _, start, end in snaps:
            fh.seek(start)
            left = end - start
            while left:
                chunk = fh.read(min(left, 1 << 20))
                dst_fh.write(chunk)
                left -= len(chunk)
    return [s for s, _, _ in snaps]


def write_compressed(src: str | Path, dst_fh) -> list[int]:
    """copy_frames into a gzip stream on dst_fh (a finished run's dump.txt.gz); the same bytes
    for the same frames (no time stamp or file name in the gzip header)."""
    with gzip.GzipFile(filename="", fileobj=dst_fh, mode="wb", compresslevel=6, mtime=0) as gz:
        return copy_frames(src, gz)


def keep_complete_frames(path: str | Path) -> int:
    """Cut a dump that a killed run left behind after its last complete frame; returns the
    number of frames kept. Resuming appends to what is left (read a snapshot at a time)."""
    path = Path(path)
    if not path.exists():
        return 0
    if path.suffix == ".gz":
        raise ValueError(f"{path}: a compressed dump is a finished one, never cut")
    snaps, end = index(path)
    if end < path.stat().st_size:
        os.truncate(path, end)
    return len(snaps)


def _frame(block: str) -> Frame:
    """One snapshot's text (from its first ITEM line) as a Frame."""
    time = None
    while not block.startswith("ITEM: TIMESTEP\n"):
        item, value, block = block.split("\n", 2)
        if item == "ITEM: TIME":
            time = float(value)
        elif item != "ITEM: UNITS":
            raise ValueError(f"unexpected dump item {item[:40]!r}")
    lines = block.split("\n", 9)[1:]
    step = int(lines[0])
    n = int(lines[2])
    header = lines[7].split()
    if header[:2] != ["ITEM:", "ATOMS"]:
        raise ValueError(f"unexpected dump layout at step {step}")
    names = header[2:]
    body = lines[8] if len(lines) > 8 else ""
    data = np.array(body.split(), dtype=float)
    if data.size != n * len(names):
        raise ValueError(f"dump frame at step {step} is truncated ({data.size} of {n * len(names)} values)")
    data = data.reshape(n, len(names))
    cols = {k: data[:, i] for i, k in enumerate(names)}
    for k in ("id", "type"):
        if k in cols:
            cols[k] = cols[k].astype(np.int64)
    return Frame(step, cols, time)


def read(path: str | Path) -> list[Frame]:
    """Every frame in memory at once: for small files and tests; the workflow streams (frames)."""
    return list(frames(path))
