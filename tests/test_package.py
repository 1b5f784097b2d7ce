"""The installed package as a user meets it: the `granmix` command beside `python -m granmix`."""
import json
import subprocess
import sys
from pathlib import Path

import pytest


def test_the_granmix_command_is_python_m_granmix():
    exe = Path(sys.executable).with_name("granmix")
    if not exe.exists():
        pytest.skip(f"{exe}: granmix is not installed into this interpreter's environment (make install)")
    args = ["classify", "--R1", "0.25", "--R2", "1", "--rho1", "2.5", "--rho2", "2.5", "--theta1", "20",
            "--theta2", "60"]
    a = subprocess.run([str(exe), *args], capture_output=True, text=True, check=True).stdout
    b = subprocess.run([sys.executable, "-m", "granmix", *args], capture_output=True, text=True, check=True).stdout
    assert a == b and json.loads(a)["phase"] in ("M", "E")
    usage = subprocess.run([str(exe), "frobnicate"], capture_output=True, text=True)
    assert usage.returncode != 0 and usage.stderr.startswith("granmix: argument cmd: invalid choice")
