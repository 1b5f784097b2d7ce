import copy
from pathlib import Path

import pytest
import yaml

from granmix import config

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="session")
def raw_config() -> dict:
    return yaml.load((ROOT / "config.yaml").read_text(), Loader=config._Loader)


@pytest.fixture
def raw(raw_config) -> dict:
    """A fresh, mutable copy of the shipped config.yaml."""
    return copy.deepcopy(raw_config)


def two_body_box(ntypes: int) -> str:
    """Head of a LAMMPS deck for a few spheres in a closed 2 cm box, SI units, newton off."""
    return f"""units si
atom_style sphere
atom_modify map array
boundary f f f
newton off
comm_modify vel yes
region box block -0.01 0.01 -0.01 0.01 -0.01 0.01
create_box {ntypes} box
"""
