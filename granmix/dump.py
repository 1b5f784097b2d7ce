"""Read LAMMPS text `dump custom` files into per-frame arrays."""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np


@dataclass
class Frame:
    step: int
    cols: dict[str, np.ndarray]

    def __getitem__(self, key: str) -> np.ndarray:
        return self.cols[key]

    @property
    def n(self) -> int:
        return len(next(iter(self.cols.values())))


def blocks_by_step(text: str) -> dict[int, str]:
    """Frame texts by step, in step order. A resumed run appends frames from its checkpoint
    on, so a step can occur twice: the later frame (from the resumed run) is the one kept."""
    by_step: dict[int, str] = {}
    for block in text.split("ITEM: TIMESTEP\n")[1:]:
        by_step[int(block.split("\n", 1)[0])] = block
    return dict(sorted(by_step.items()))


def join_blocks(blocks) -> str:
    return "".join("ITEM: TIMESTEP\n" + b for b in blocks)


def parse_text(text: str) -> list[Frame]:
    """Frames in step order, one per step (see blocks_by_step)."""
    return [_frame(b) for b in blocks_by_step(text).values()]


def keep_complete_frames(path: str | Path) -> int:
    """Cut a dump that a killed run left behind after its last complete frame; returns the
    number of frames kept. Resuming appends to what is left."""
    path = Path(path)
    text = path.read_text() if path.exists() else ""
    blocks = text.split("ITEM: TIMESTEP\n")[1:]
    kept = []
    for block in blocks:
        if not block.endswith("\n"):            # the last line was cut mid-write
            break
        try:
            _frame(block)
        except (ValueError, IndexError):
            break
        kept.append(block)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(join_blocks(kept))
    tmp.replace(path)
    return len(kept)


def _frame(block: str) -> Frame:
    lines = block.split("\n", 8)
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
    return Frame(step, cols)


def read(path: str | Path) -> list[Frame]:
    return parse_text(Path(path).read_text())
