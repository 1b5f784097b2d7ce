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
