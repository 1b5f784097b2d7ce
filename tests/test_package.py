"""The installed package as a user meets it: the `granmix` command beside `python -m granmix`, and
a wheel that carries everything a deck needs (templates, the plugin's sources, the config schema)."""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PLUGIN_BUILD = Path("granmix", "engines", "lammps", "plugin_src", "build")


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


def _checkout_copy(dst: Path) -> Path:
    """What the wheel is built from: the checkout's top-level files, granmix/ and templates/, copied, so
    the build's build/ and egg-info stay out of the checkout. A stand-in library in the plugin's build/
    makes sure the build folder is left out even before the plugin was ever built."""
    dst.mkdir()
    for f in ROOT.iterdir():
        if f.is_file():
            shutil.copy2(f, dst / f.name)
    junk = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info")
    for folder in ("granmix", "templates"):
        shutil.copytree(ROOT / folder, dst / folder, ignore=junk)
    (dst / PLUGIN_BUILD).mkdir(parents=True, exist_ok=True)
    (dst / PLUGIN_BUILD / "stand-in.so").write_bytes(b"not a library")
    return dst


def build_wheel(src: Path, out: Path) -> list[str]:
    """The file list of the wheel that `pip wheel` builds from src (no deps, no build isolation)."""
    env = dict(os.environ, PIP_DISABLE_PIP_VERSION_CHECK="1", PIP_NO_INPUT="1")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                           "-w", str(out), str(src)], capture_output=True, text=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    wheels = sorted(out.glob("granmix-*.whl"))
    assert len(wheels) == 1, wheels
    with zipfile.ZipFile(wheels[0]) as z:
        return z.namelist()


def expected_wheel_files(src: Path) -> set[str]:
    """Every file of the package (its modules, the plugin's sources, the config schema) and every deck
    template, templates/X as granmix/templates/X; never the plugin's build/ nor caches."""
    def files(top: Path):
        return [f for f in top.rglob("*") if f.is_file() and "__pycache__" not in f.parts]
    package = {f.relative_to(src).as_posix() for f in files(src / "granmix")
               if not f.relative_to(src).is_relative_to(PLUGIN_BUILD)}
    templates = {"granmix/templates/" + f.relative_to(src / "templates").as_posix() for f in files(src / "templates")}
    return package | templates


def test_the_wheel_carries_the_templates_and_the_plugin_sources(tmp_path):
    src = _checkout_copy(tmp_path / "src")
    names = build_wheel(src, tmp_path / "wheel")
    expected = expected_wheel_files(src)
    assert {n for n in expected if n.startswith("granmix/templates/")}, "no templates found in the checkout"
    assert {n for n in expected if n.endswith(".cpp")} and {n for n in expected if n.endswith(".h")}
    missing = sorted(expected - set(names))
    assert not missing, f"the wheel lacks {missing}"
    built = [n for n in names if n.startswith(PLUGIN_BUILD.as_posix() + "/")]
    assert not built, f"the wheel carries the plugin's build folder: {built}"
    stray = [n for n in names if not n.startswith(("granmix/", "granmix-"))]
    assert not stray, f"the wheel installs outside granmix/: {stray}"
