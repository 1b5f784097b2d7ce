"""An engine never outlives the workflow that started it: jobs are threads of one Snakemake
process, so a SIGKILLed Snakemake must take its engines with it (engines.dies_with_caller)."""
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from granmix.engines import dies_with_caller


@pytest.mark.skipif(shutil.which("setpriv") is None, reason="util-linux setpriv not installed")
def test_an_engine_dies_when_the_process_that_started_it_is_killed(tmp_path):
    pidfile = tmp_path / "engine.pid"
    # the caller: a thread runs the "engine" (a shell that records its pid, then sleeps), as a job does
    caller = subprocess.Popen([sys.executable, "-c", f"""
import subprocess, threading
from granmix.engines import dies_with_caller
t = threading.Thread(target=subprocess.run, args=(dies_with_caller(
    ["sh", "-c", "echo $$ > {pidfile}; exec sleep 60"]),))
t.start(); t.join()
"""])
    for _ in range(200):
        if pidfile.exists() and pidfile.read_text().strip():
            break
        time.sleep(0.05)
    engine = int(pidfile.read_text())
    os.kill(engine, 0)                                     # running
    caller.send_signal(signal.SIGKILL)
    caller.wait()
    for _ in range(100):
        try:
            os.kill(engine, 0)
        except ProcessLookupError:
            return
        try:
            os.waitpid(engine, os.WNOHANG)                 # reaped by init, not us; harmless
        except ChildProcessError:
            pass
        time.sleep(0.05)
    os.kill(engine, signal.SIGKILL)
    pytest.fail("the engine outlived the killed process that started it")


def test_without_setpriv_the_command_is_unchanged(monkeypatch):
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert dies_with_caller(["lmp", "-in", "in.lammps"]) == ["lmp", "-in", "in.lammps"]
