"""Reading dumps a snapshot at a time: the same frames as the whole-text reader, the resumed
run's later copy of a step, a cut tail left alone and cut off, bounded memory."""
import gzip
import io
import subprocess
import sys

import numpy as np
import pytest

from granmix import dump


def snapshot(step: int, n: int, seed: int) -> str:
    rng = np.random.default_rng(seed)
    rows = "\n".join(f"{k + 1} {1 + k % 2} {rng.uniform(1e-4, 2e-4):.6g} {rng.normal():.6g} {rng.normal():.6g} "
                     f"{rng.normal():.6g} {rng.normal():.6g} {rng.normal():.6g}" for k in range(n))
    return (f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{n}\nITEM: BOX BOUNDS ff ff pp\n-1 1\n-1 1\n0 1\n"
            f"ITEM: ATOMS id type radius x y z vx vy\n{rows}\n")


def timed(step: int, n: int, seed: int, dt: float = 2.5e-5, units: bool = False) -> str:
    """A snapshot as LAMMPS writes it with dump_modify time yes (units yes: the first one)."""
    return ("ITEM: UNITS\nsi\n" if units else "") + f"ITEM: TIME\n{step * dt:.16g}\n" + snapshot(step, n, seed)


def test_snapshots_with_their_time_and_units(tmp_path):
    """LAMMPS' UNITS (first snapshot of each engine call) and TIME items belong to the snapshot
    after them: read, kept by copies, and a cut inside them is a cut snapshot."""
    text = timed(0, 4, 0, units=True) + timed(100, 4, 1) + timed(200, 4, 2) + timed(100, 4, 3, units=True) + \
        timed(200, 4, 4)                                  # a resumed call appends from step 100 on
    path = tmp_path / "frames.part"
    path.write_text(text)
    got = list(dump.frames(path))
    assert [f.step for f in got] == [0, 100, 200]
    assert [f.time for f in got] == pytest.approx([0.0, 2.5e-3, 5e-3])
    assert np.array_equal(got[1]["x"], dump.parse_text(snapshot(100, 4, 3))[0]["x"])     # the later copy
    assert [f.time for f in dump.parse_text(text)] == [f.time for f in got]
    out = io.BytesIO()
    dump.copy_frames(path, out)
    assert out.getvalue().decode() == timed(0, 4, 0, units=True) + timed(100, 4, 3, units=True) + timed(200, 4, 4)
    for cut in ("ITEM: UNITS\nsi\nITEM: TI", "ITEM: TIME\n0.005", "ITEM: TIME\n0.005\nITEM: TIMESTEP\n2"):
        path.write_text(timed(0, 4, 0, units=True) + cut)
        assert dump.keep_complete_frames(path) == 1 and path.read_text() == timed(0, 4, 0, units=True)


def test_a_finished_dump_is_compressed_and_read_as_the_text(tmp_path):
    """write_compressed: the frames of a resumed run's text, one per step, gzip; the same bytes
    for the same frames; every reader takes the .gz as it takes the text; never cut in place."""
    text = "".join(timed(s, 6, s, units=s == 0) for s in range(0, 401, 100)) + \
        "".join(timed(s, 6, s + 7, units=s == 200) for s in range(200, 501, 100))
    part = tmp_path / "frames.part"
    part.write_text(text)
    gz = tmp_path / "dump.txt.gz"
    with open(gz, "wb") as fh:
        assert dump.write_compressed(part, fh) == [0, 100, 200, 300, 400, 500]
    plain = io.BytesIO()
    dump.copy_frames(part, plain)
    assert gzip.decompress(gz.read_bytes()) == plain.getvalue()
    assert gz.stat().st_size < 0.6 * len(plain.getvalue())
    again = io.BytesIO()
    dump.write_compressed(part, again)
    assert again.getvalue() == gz.read_bytes()            # no time stamp: reproducible
    assert dump.steps(gz) == dump.steps(part)
    for a, b in zip(dump.frames(gz), dump.frames(part), strict=True):
        assert a.step == b.step and a.time == b.time and all(np.array_equal(a[k], b[k]) for k in a.cols)
    assert np.array_equal(dump.last_frame(gz)["vy"], dump.last_frame(part)["vy"])
    back = io.BytesIO()
    dump.copy_frames(gz, back)                           # a continuation decompresses it to frames.part
    assert back.getvalue() == plain.getvalue()
    with pytest.raises(ValueError, match="never cut"):
        dump.keep_complete_frames(gz)


@pytest.mark.parametrize("damage", ["cut", "not_gzip", "corrupt"])
def test_a_damaged_gz_gives_its_whole_snapshots_and_never_a_traceback(tmp_path, damage):
    """A dump.txt.gz cut short, overwritten with text, or with flipped bytes: index keeps the
    snapshots read whole before the damage (so the frame count check names the file)."""
    part = tmp_path / "frames.part"
    part.write_text("".join(timed(s, 50, s, units=s == 0) for s in range(0, 2001, 100)))
    gz = tmp_path / "dump.txt.gz"
    with open(gz, "wb") as fh:
        dump.write_compressed(part, fh)
    data = gz.read_bytes()
    if damage == "cut":
        gz.write_bytes(data[: len(data) // 2])
    elif damage == "not_gzip":
        gz.write_bytes(part.read_bytes()[:5000])
    else:
        gz.write_bytes(data[:200] + bytes(b ^ 0xFF for b in data[200:260]) + data[260:])
    snaps, end = dump.index(gz)
    assert len(snaps) < 21 and (not snaps or end == snaps[-1][2])
    assert dump.steps(gz) == [s for s, _, _ in snaps]
    assert [f.step for f in dump.frames(gz, snaps)] == dump.steps(gz)


def test_streamed_frames_are_the_whole_text_frames(tmp_path):
    # a run to step 400, killed; its resume from step 200 appended 200..500 (other numbers)
    text = "".join(snapshot(s, 7, s) for s in range(0, 401, 100)) + "".join(
        snapshot(s, 7, s + 1) for s in range(200, 501, 100))
    path = tmp_path / "frames.part"
    path.write_text(text)
    whole = dump.parse_text(text)
    streamed = list(dump.frames(path))
    assert [f.step for f in streamed] == [f.step for f in whole] == dump.steps(path) == [0, 100, 200, 300, 400, 500]
    for a, b in zip(whole, streamed):
        assert a.cols.keys() == b.cols.keys() and all(np.array_equal(a[k], b[k]) for k in a.cols)
    assert np.array_equal(dump.last_frame(path)["x"], whole[-1]["x"])
    out = io.BytesIO()
    assert dump.copy_frames(path, out) == [0, 100, 200, 300, 400, 500]
    assert out.getvalue().decode() == "".join(dump.blocks_by_step(text).values())


@pytest.mark.parametrize("cut", [1, 20, -5, -1])
def test_a_tail_cut_mid_write_is_not_a_frame_and_is_cut_off(tmp_path, cut):
    full = "".join(snapshot(s, 5, s) for s in (0, 10, 20))
    last = full.rindex("ITEM: TIMESTEP")
    text = full[: last + cut] if cut > 0 else full[:cut]          # inside the last snapshot
    path = tmp_path / "frames.part"
    path.write_text(text)
    snaps, end = dump.index(path)
    assert [s for s, _, _ in snaps] == [0, 10] and end == last
    assert dump.keep_complete_frames(path) == 2
    assert path.read_text() == full[:last]                        # appending continues from here
    assert dump.keep_complete_frames(path) == 2 and path.read_text() == full[:last]


def test_reading_a_large_dump_keeps_one_frame_in_memory(tmp_path):
    """Peak memory of stepping through 60 frames of 20,000 atoms (~80 MB of text) stays far below
    the file's size (the whole-text reader held it several times over)."""
    path = tmp_path / "big.txt"
    with open(path, "w") as fh:
        for s in range(60):
            fh.write(snapshot(s, 20_000, s))
    size_mb = path.stat().st_size / 1e6
    code = ("import resource, sys; from granmix import dump\n"
            "base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss\n"
            "n = sum(f.n for f in dump.frames(sys.argv[1]))\n"
            "print(n, (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base) / 1e3)")
    out = subprocess.run([sys.executable, "-c", code, str(path)], capture_output=True, text=True, check=True).stdout
    n, grew_mb = out.split()
    assert int(n) == 60 * 20_000 and size_mb > 70
    assert float(grew_mb) < 0.25 * size_mb, (grew_mb, size_mb)
