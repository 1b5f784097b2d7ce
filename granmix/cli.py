"""Command line: `python -m granmix classify|estimate ...`."""
from __future__ import annotations

import argparse
import json
import math
import sys

from . import phase
from .config import ConfigError, load, pair

# classify's pair options and the config case keys they stand for: the pair is validated
# by config.pair, the rules (ranges) of every config case
PAIR_OPTIONS = {"R1": "R1_mm", "R2": "R2_mm", "rho1": "rho1_g_cm3", "rho2": "rho2_g_cm3",
                "theta1": "theta1_deg", "theta2": "theta2_deg"}
OPTION_OF = {v: k for k, v in PAIR_OPTIONS.items()} | {"surface_tension_N_m": "gamma"}
GAMMA = 0.072       # N/m, water: --gamma when not given

# serial cost of the generated decks on this 2-core machine class: default-profile
# runs of 4a/4c dry (0.38 / 0.45 us per atom-step) and bridge-model wet runs
# (docs/benchmarks/capillary_cost.md: 0.56 at N = 2000, 0.73 at N = 8000)
US_PER_ATOM_STEP = {"dry": 0.42, "wet": 0.65}


def _option(section: str, key: str) -> str:
    return f"{section}: --{OPTION_OF[key]}"


def _classify(args) -> int:
    given = [k for k in (*PAIR_OPTIONS, "gamma") if getattr(args, k) is not None]
    if args.case is not None and given:
        print(f"classify: give either a CASE or the pair options --{' --'.join(PAIR_OPTIONS)} [--gamma], "
              f"not both (got case {args.case!r} and --{given[0]})", file=sys.stderr)
        return 2
    if args.case is not None:
        cfg = load(args.config)
        if args.case not in cfg.cases:
            print(f"classify: no case {args.case!r} in {args.config}", file=sys.stderr)
            return 2
        c = cfg.cases[args.case]
        if not c.wet:
            print(json.dumps({"case": args.case, "phase": None, "reason": "dry case: no liquid"}))
            return 0
        res = phase.classify_case(c)
        out = {"case": args.case} | res.as_dict()
    else:
        missing = [k for k in PAIR_OPTIONS if getattr(args, k) is None]
        if missing:
            print(f"classify: give a CASE or all of --{' --'.join(PAIR_OPTIONS)} (missing --{missing[0]})",
                  file=sys.stderr)
            return 2
        case = pair({key: getattr(args, opt) for opt, key in PAIR_OPTIONS.items()},
                    GAMMA if args.gamma is None else args.gamma, "classify", where=_option)
        try:
            res = phase.classify_case(case)
        except (ValueError, ArithmeticError) as e:      # cannot happen inside the validated ranges
            print(f"classify: {e}", file=sys.stderr)
            return 2
        out = res.as_dict()
    print(json.dumps(out, indent=1))
    return 0


def _estimate(args) -> int:
    from . import packing
    from .scene import derive
    cfg = load(args.config, args.fidelity)
    total = 0.0
    print(f"profile {cfg.fidelity}: estimated serial cost per simulation")
    print(f"{'sim':>5} {'cases':<10} {'N':>6} {'steps':>8} {'dt (s)':>9} {'rev':>5} {'est (min)':>9}")
    for sim in cfg.sims():
        s = derive(cfg, sim)
        n = packing.build(s).n
        est = n * s.total_steps * US_PER_ATOM_STEP["wet" if s.wet else "dry"] * 1e-6
        total += est
        cases = ",".join(c for c, si in cfg.sim_of.items() if si == sim)
        print(f"{sim:>5} {cases:<10} {n:>6} {s.total_steps:>8} {s.timestep:>9.3g} "
              f"{s.revolutions:>5.2g} {est / 60:>9.1f}")
    print(f"total {total / 60:.0f} core-minutes, about {total / 120:.0f} min with -j2 "
          f"(at {US_PER_ATOM_STEP['dry']}/{US_PER_ATOM_STEP['wet']} us per atom-step dry/wet)")
    return 0


def _status(args) -> int:
    from pathlib import Path
    from . import status
    cfg = load(args.config, args.fidelity)
    print(status.render(status.table(cfg, Path(args.results)), profile=cfg.fidelity))
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage mistakes in one line (exit 2), like a bad config value."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {' '.join(str(message).split())} (see --help)\n")


def _unlock(args) -> int:
    from pathlib import Path
    from .locks import unlock_if_stale
    print(unlock_if_stale(Path(".")))
    return 0


def main(argv=None) -> int:
    ap = _Parser(prog="python -m granmix")
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("classify", help="Li & McCarthy phase of a case or of any pair")
    c.add_argument("case", nargs="?")
    c.add_argument("--config", default="config.yaml")
    for k, unit in (("R1", "mm"), ("R2", "mm"), ("rho1", "g/cm^3"), ("rho2", "g/cm^3"),
                    ("theta1", "deg"), ("theta2", "deg")):
        c.add_argument(f"--{k}", type=float, help=unit)
    c.add_argument("--gamma", type=float, default=None,
                   help=f"surface tension, N/m (Bond numbers only; default {GAMMA})")
    e = sub.add_parser("estimate", help="particle counts and serial cost of a profile")
    e.add_argument("--config", default="config.yaml")
    e.add_argument("--fidelity", default=None)
    st = sub.add_parser("status", help="done / running / waiting / failed for every case")
    st.add_argument("--config", default="config.yaml")
    st.add_argument("--fidelity", default=None)
    st.add_argument("--results", default="results")
    sub.add_parser("unlock", help="remove the snakemake lock a killed run left (only if none is alive here)")
    args = ap.parse_args(argv)
    try:
        return {"classify": _classify, "estimate": _estimate, "status": _status,
                "unlock": _unlock}[args.cmd](args)
    except ConfigError as err:
        print(err, file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
