"""Step logs when the workflow's jobs run as threads of one Snakemake process (profiles/default:
force-use-threads): each job's output lands in its own log, never in another's."""
import sys
import threading

import pytest

from granmix import pipeline


def test_concurrent_steps_write_only_to_their_own_logs(tmp_path):
    before_out, before_err = sys.stdout, sys.stderr
    turns = threading.Barrier(2)

    def step(name):
        with pipeline.step_log(tmp_path / f"{name}.log", f"step {name}"):
            for k in range(20):
                turns.wait()                      # both steps are inside their logs, interleaved
                print(f"{name} line {k}")
                sys.stderr.write(f"{name} error line {k}\n")

    threads = [threading.Thread(target=step, args=(n,)) for n in ("a", "b")]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for name, other in (("a", "b"), ("b", "a")):
        text = (tmp_path / f"{name}.log").read_text()
        assert text.count(f"{name} line ") == 20 and text.count(f"{name} error line ") == 20
        assert f"{other} line" not in text and f"{other} error" not in text
        assert text.splitlines()[-1] == f"step {name}: done in " + text.splitlines()[-1].split("done in ")[1]
    assert sys.stdout is before_out and sys.stderr is before_err


def test_a_thread_outside_any_step_writes_where_it_did(tmp_path, capsys):
    inside, outside = threading.Event(), threading.Event()

    def step():
        with pipeline.step_log(tmp_path / "job.log", "job"):
            inside.set()
            outside.wait(5)
            print("job output")

    t = threading.Thread(target=step)
    t.start()
    inside.wait(5)
    print("scheduler output")                     # the main thread while the job's log is open
    outside.set()
    t.join()
    assert "scheduler output" in capsys.readouterr().out
    log = (tmp_path / "job.log").read_text()
    assert "job output" in log and "scheduler output" not in log


def test_a_failing_step_logs_its_error_and_restores_the_streams(tmp_path):
    before = sys.stdout
    with pytest.raises(RuntimeError, match="engine said no"):
        with pipeline.step_log(tmp_path / "fail.log", "simulate 4c"):
            print("partial")
            raise RuntimeError("engine said no")
    text = (tmp_path / "fail.log").read_text()
    assert "partial" in text and "simulate 4c: failed after" in text and "engine said no" in text
    assert sys.stdout is before
