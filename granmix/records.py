"""Every file granmix writes or reads back as a result: JSON and CSV, written so that a kill
never leaves half a file, read back with one line naming a damaged one."""
from __future__ import annotations

import csv
import io
import json
import os
from pathlib import Path


class ResultError(RuntimeError):
    """A file of results/ that cannot be used, named with what to do about it (one line)."""


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def write_with(path, fill) -> None:
    """Write new through fill(binary file), fsync, rename: at every instant the old file or the
    complete new one exists (fill may stream: a large file never sits in memory)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        with open(tmp, "wb") as fh:
            fill(fh)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    _fsync_dir(path.parent)


def write_text(path, text: str) -> None:
    """write_with for a text."""
    write_with(path, lambda fh: fh.write(text.encode()))


def write_json(path, obj) -> None:
    write_text(path, json.dumps(obj, indent=1, default=float) + "\n")


def write_csv(rows: list[dict], path, columns: list[str] | None = None) -> None:
    """Rows as CSV, floats to 6 significant digits, missing cells empty; written as write_text."""
    buf = io.StringIO(newline="")
    wr = csv.DictWriter(buf, columns or list(rows[0]), restval="")
    wr.writeheader()
    for r in rows:
        wr.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    write_text(path, buf.getvalue())


def read_json(path) -> dict:
    """A JSON result, or one line naming the file that is unreadable and what to do."""
    path = Path(path)
    try:
        obj = json.loads(path.read_text())
    except FileNotFoundError:
        raise ResultError(f"{path}: missing (rerun snakemake to make it)") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise ResultError(f"{path}: not valid JSON ({e}); it is damaged: delete it and rerun snakemake "
                          "to make it again") from None
    if not isinstance(obj, dict):
        raise ResultError(f"{path}: holds {type(obj).__name__}, not an object; delete it and rerun snakemake")
    return obj
