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


def parse_text(text: str) -> list[Frame]:
    frames = []
    for block in text.split("ITEM: TIMESTEP\n")[1:]:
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
        frames.append(Frame(step, cols))
    return frames


def read(path: str | Path) -> list[Frame]:
    return parse_text(Path(path).read_text())
