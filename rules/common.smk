# Config, validated once at parse time, and the case -> simulation lookups.
import sys
from pathlib import Path

from granmix.config import ConfigError, load_raw, parse as parse_config
from granmix.packing import PackingError, check_fits
from granmix.scene import derive
from granmix import pipeline

try:
    RAW = load_raw(config.get("config_file", "config.yaml"))
    CFG = parse_config(RAW, config.get("fidelity"))
    SCENES = {sim: derive(CFG, sim) for sim in CFG.sims()}
    for scene in SCENES.values():
        check_fits(scene)
    DIGEST = {sim: s.digest() for sim, s in SCENES.items()}
except (ConfigError, PackingError, ValueError) as err:
    sys.stderr.write(f"{err}\n")
    sys.exit(1)

CASES = list(CFG.cases)
WET = CFG.wet_cases()
RESULTS = Path("results")


def sim_of(w):
    return CFG.sim_of[w.case]


def sim_is(w):
    return f"results/sims/{sim_of(w)}/is.json"


def partner_is(w):
    return f"results/{CFG.cases[w.case].dry_partner}/is.json"


wildcard_constraints:
    case="[^/]+",
    sim="[^/]+",
    point="[^/]+",
