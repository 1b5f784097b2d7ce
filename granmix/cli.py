"""Command line: `python -m granmix classify|estimate ...`."""
from __future__ import annotations

import argparse
import json
import os
import sys

from . import phase
from .config import ConfigError, load_workflow, named_after, pair, parse

# classify's pair options and the config case keys they stand for: the pair is validated
# by config.pair, the rules (ranges) of every config case
PAIR_OPTIONS = {"R1": "R1_mm", "R2": "R2_mm", "rho1": "rho1_g_cm3", "rho2": "rho2_g_cm3",
                "theta1": "theta1_deg", "theta2": "theta2_deg"}
OPTION_OF = {v: k for k, v in PAIR_OPTIONS.items()} | {"surface_tension_N_m": "gamma"}
GAMMA = 0.072       # N/m, water: --gamma when not given


def _config_args(p) -> None:
    """--config (the base file) and --configfile (merged on top, as snakemake --configfile does)."""
    p.add_argument("--config", default="config.yaml", help="the base config (default: config.yaml)")
    # one file per flag (repeat it for more): a list after one flag would swallow classify's CASE
    p.add_argument("--configfile", action="append", default=[], metavar="F",
                   help="a file merged on top of it, mappings key by key (as snakemake --configfile); "
                        "repeat for more, merged in order")


def _load_raw(args) -> dict:
    """The raw config these arguments name: --config, then every --configfile merged on it."""
    raw, args.config_files = load_workflow(args.configfile, {}, default=args.config)
    return raw


def load(args, fidelity: str | None = None):
    """The validated config these arguments name, for profile `fidelity`."""
    return parse(_load_raw(args), fidelity)


def _option(section: str, key: str) -> str:
    return f"{section}: --{OPTION_OF[key]}"


def _classify(args) -> int:
    given = [k for k in (*PAIR_OPTIONS, "gamma") if getattr(args, k) is not None]
    if args.case is not None and given:
        print(f"classify: give either a CASE or the pair options --{' --'.join(PAIR_OPTIONS)} [--gamma], "
              f"not both (got case {args.case!r} and --{given[0]})", file=sys.stderr)
        return 2
    if args.case is not None:
        cfg = load(args)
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
    # SI, as granmix computes: config.yaml's mm, g/cm^3 and degrees converted once (config.py)
    print(json.dumps(out | {"units": {"R1, R2": "m", "rho1, rho2": "kg/m^3", "theta1, theta2": "rad",
                                      "alpha, beta, Bo, Re, lambda": "dimensionless"}}, indent=1))
    return 0


def _estimate(args) -> int:
    from . import cost as engine_cost, packing, stiffness
    from .config import expected_count
    from .records import write_csv
    from .scene import derive, not_simulated, resolving_drum_in_large_d
    cfg = load(args, args.fidelity)
    if args.study:
        return _estimate_study(args, cfg)
    prof = cfg.profile
    cost_factor, speed_line = _machine_factor(prof.mpi_ranks, args.results)
    total = longest = 0.0
    print(f"profile {cfg.fidelity}: estimated engine core-minutes per simulation, all its {prof.replicates} "
          f"seed(s) together (core-min)")
    print(f"{'sim':>5} {'cases':<10} {'N':>6} {'steps':>8} {'dt (s)':>9} {'rev':>5} {'core-min':>9}  resolution")

    def cost(c, sim):
        s = derive(c, sim)
        n = packing.build(s).n
        return s, n, engine_cost.core_seconds(s, n) * c.profile.replicates * cost_factor

    refused, table = [], []
    for sim in cfg.sims():
        try:
            s, n, est = cost(cfg, sim)
        except ConfigError as err:         # the other cases still get their row; the exit says no
            refused.append(sim)
            print(f"{sim:>5} REFUSED: {named_after(err, args.config_files)}")
            continue
        skipped = not_simulated(cfg, s)
        total += 0.0 if skipped else est
        longest += 0.0 if skipped else engine_cost.core_seconds(s, n, longest=True) * prof.replicates * cost_factor
        cases = ",".join(c for c, si in cfg.sim_of.items() if si == sim)
        note = "resolved"
        if s.unresolved:
            # what resolving it would cost: the drum grown to the floor, stiffened if that bed's
            # load asks for it (youngs_modulus_rule bed_load), nothing else changed
            d = max(resolving_drum_in_large_d(cfg, cfg.cases[sim]), s.drum_radius / max(s.radius))
            s2 = derive(cfg.with_profile(drum_diameter_in_large_d=d, min_particles=0, affordable_particles=0,
                                         youngs_modulus_rule="bed_load"), sim)
            n2 = expected_count(s2.drum_radius, cfg.cases[sim], s2.slab_depth, prof.packing_fraction,
                                prof.size_spread)
            est2 = engine_cost.core_seconds(s2, n2) * prof.replicates * cost_factor
            note = (f"UNRESOLVED ({s.unresolved}){'' if not skipped else ', not simulated'}; resolving: "
                    f"{d:.0f} large diameters, N ~ {n2:.0f}"
                    + (f", E {s2.youngs_modulus:.2g} Pa (its bed load)" if s2.youngs_modulus_why else "")
                    + f", ~{est2 / 60:.0f} core-min")
        if s.youngs_modulus_why:
            note += f"; E {s.youngs_modulus:.2g} Pa (its bed load, youngs_modulus_rule bed_load)"
        if engine_cost.mixture_key(s.radius) not in engine_cost.MIXTURE_FACTOR:
            note += f"; {engine_cost.unpriced_note(s.radius)}"
        if not skipped and (far := stiffness.beyond_measured(max(s.radius) / min(s.radius))):
            note += f"; {far}"
        # a scene never built costs nothing here: its row names what resolving it would cost
        cost_col = f"{'-':>9}" if skipped else f"{est / 60:>9.1f}"
        print(f"{sim:>5} {cases:<10} {n:>6} {s.total_steps:>8} {s.timestep:>9.3g} "
              f"{s.revolutions:>5.2g} {cost_col}  {note}")
        table.append({"sim": sim, "cases": cases, "n_particles": n, "steps": s.total_steps, "timestep_s": s.timestep,
                      "revolutions": s.revolutions, "youngs_modulus_Pa": s.youngs_modulus,
                      "estimated_core_min": None if skipped else round(est / 60, 2), "machine_factor": cost_factor,
                      "resolution": note})
    style = engine_cost.style_of(prof.engine, prof.contact_style)
    # -j2 on this 2-core machine: one single-rank run a core; a multi-rank profile is a cluster's
    on_two = (f"about {total / 120:.0f} min with -j2 if nothing else runs" if prof.mpi_ranks == 1 else
              f"runs of {prof.mpi_ranks} ranks each: for a cluster (README: On a SLURM cluster)")
    print(f"total {total / 60:.0f} core-minutes, {on_two} "
          f"({prof.engine} {style}: "
          f"{engine_cost.us_per_atom_step(style, False):.3g} us per atom-step dry"
          + (f", {engine_cost.us_per_atom_step(style, True):.3g} wet" if (style, True) in engine_cost.US_PER_ATOM_STEP
             else "") + " on the calibration machines, times each mixture's factor, granmix/cost.py)")
    print(speed_line)
    if longest > total:
        print(f"runs without a plateau are lengthened by {prof.revolutions_step:g} revolutions up to "
              f"{prof.revolutions_cap:g}: at most {longest / 60:.0f} core-minutes"
              + (f", {longest / 120:.0f} min with -j2" if prof.mpi_ranks == 1 else ""))
    if args.csv and table:
        write_csv(table, args.csv)
    if refused:
        print(f"refused before any simulation: {', '.join(refused)} (the total leaves them out)", file=sys.stderr)
        return 2
    return 0


def _machine_factor(mpi_ranks: int, results) -> tuple[float, str]:
    """What an engine second here costs over one of the calibration machines (`granmix probe`,
    granmix/machine_speed.py) and the line that says so; 1 for a multi-rank profile, whose runs
    go to a cluster's nodes, not to this machine."""
    from . import machine_speed
    if mpi_ranks > 1:
        return 1.0, (f"{machine_speed.CALIBRATION}: runs of {mpi_ranks} ranks are for a cluster, "
                     f"whose nodes this machine's probe does not measure")
    return machine_speed.load(results)


def _estimate_study(args, cfg) -> int:
    """Every run a study really simulates (shared scenes once), its particle count and estimated
    core-seconds (granmix/cost.py, at this machine's speed when it is probed: column
    machine_factor); --csv keeps the list, so that a study's estimate can be written down before
    it runs and checked against its measured times after."""
    from . import accuracy, cost as engine_cost, packing
    from .records import write_csv
    if args.study not in cfg.studies:
        print(f"estimate: config.yaml has no study section {args.study!r}", file=sys.stderr)
        return 2
    raw = _load_raw(args)
    pts = accuracy.points(raw, cfg, args.study)
    scns = accuracy.scenes(pts)
    cost_factor, speed_line = _machine_factor(max((s.mpi_ranks for s in scns.values()), default=1), args.results)
    rows = []
    if args.fidelity:
        print(f"estimate: --study {args.study}: the study's own base profile sets the scenes, not --fidelity",
              file=sys.stderr)
    for point, run in sorted(set(accuracy.runs(pts, scns).values())):
        s = scns[(point, run)]
        n = packing.build(s).n
        rows.append({"point": point, "run": run, "contact_style": s.contact_style, "wet": s.wet, "n_particles": n,
                     "steps": s.total_steps, "estimated_s": engine_cost.core_seconds(s, n) * cost_factor,
                     "machine_factor": cost_factor})
        print(f"{point:<32} {run:<7} N={n:>6} steps={s.total_steps:>8} {rows[-1]['estimated_s'] / 60:6.1f} core-min")
    total = sum(r["estimated_s"] for r in rows)
    print(f"study {args.study}: {len(rows)} runs, {total / 60:.0f} core-minutes, about {total / 120:.0f} min with -j2 if nothing else runs")
    print(speed_line)
    if args.csv and rows:
        write_csv(rows, args.csv)
    return 0


def _probe(args) -> int:
    """One fixed short deck, timed on this machine against the calibration machines (granmix/machine_speed.py)."""
    import tempfile
    from . import machine_speed
    if args.repeats is not None and args.repeats < 1:
        print(f"probe: --repeats {args.repeats}: at least 1", file=sys.stderr)
        return 2
    from .engines import EngineError
    try:
        with tempfile.TemporaryDirectory(prefix="granmix-probe-") as work:
            rec = machine_speed.measure(work, args.repeats)
    except EngineError as err:
        print(err, file=sys.stderr)
        return 1
    print(machine_speed.describe(rec))
    print(f"written to {machine_speed.save(rec, args.results)}: `estimate` now prices at this machine's speed")
    return 0


def _status(args) -> int:
    from pathlib import Path
    from . import status
    cfg = load(args, args.fidelity)
    print(status.render(status.table(cfg, Path(args.results)), profile=cfg.fidelity))
    note = status.nothing_found(cfg, Path(args.results))
    if note:
        print(note, file=sys.stderr)
    return 0


class _Parser(argparse.ArgumentParser):
    """Usage mistakes in one line (exit 2), like a bad config value."""

    def error(self, message):
        self.exit(2, f"{self.prog}: {' '.join(str(message).split())} (see --help)\n")


def _floor(args) -> int:
    """The protocol's zero and its signal, before any simulation: the floor-corrected IS of
    each case's segregated start (should be clearly > 0) and of the same bed with its
    (type, radius) pairs shuffled, i.e. perfectly mixed (should be about 0), averaged as the
    verdict averages frames (stats.asymptotic_corrected)."""
    import numpy as np
    from . import mixing, packing, stats
    from .records import write_csv
    from .scene import derive
    cfg = load(args, args.fidelity)
    a = cfg.analysis
    rows = []
    for sim in cfg.sims():
        s = derive(cfg, sim)
        pk = packing.build(s)
        x, y, r, t = pk.pos[:, 0], pk.pos[:, 1], pk.radius, pk.type
        cell = a.cell_size_in_large_d * 2.0 * max(s.radius)
        kw = dict(cell_size=cell, n_shuffles=a.floor_shuffles)
        start = mixing.frame_is(x, y, r, t, s.drum_radius, a.radial_bins, a.sector_bins, a.min_cell_particles,
                                seed=0, **kw)
        rng = np.random.default_rng(1)
        mixed = []
        for k in range(args.frames):
            perm = rng.permutation(pk.n)
            mixed.append(mixing.frame_is(x, y, r[perm], t[perm], s.drum_radius, a.radial_bins, a.sector_bins,
                                         a.min_cell_particles, seed=k + 1, **kw))
        row = {"sim": sim, "n_particles": pk.n, "drum_in_large_d": s.drum_radius / max(s.radius),
               "cell_size_mm": cell * 1e3}
        for g in ("cells", "radial", "polar"):
            raw, floor = mixing.measure_name(g), mixing.measure_name(g, "floor")
            corr = stats.asymptotic_corrected([m[raw][0] for m in mixed], [m[floor][0] for m in mixed])
            row |= {f"{raw}_mixed_raw": float(np.mean([m[raw][0] for m in mixed])),
                    f"{raw}_mixed_corr": corr["mean"], f"{raw}_mixed_corr_sem": corr["sem"],
                    f"{raw}_start_raw": start[raw][0], f"{raw}_start_corr": start[mixing.measure_name(g, "corr")][0]}
        rows.append(row)
        print(f"{sim:>4} N={pk.n:>6}  IS_cells: start {row['IS_cells_start_corr']:.3f} (raw "
              f"{row['IS_cells_start_raw']:.3f}), mixed {row['IS_cells_mixed_corr']:.3f} +- "
              f"{row['IS_cells_mixed_corr_sem']:.3f} (raw {row['IS_cells_mixed_raw']:.3f});  IS_radial mixed raw "
              f"{row['IS_radial_mixed_raw']:.3f} -> corrected {row['IS_radial_mixed_corr']:.3f}")
    if args.csv:
        write_csv(rows, args.csv)
    return 0


def _protocols(args) -> int:
    """Every wet case: the verdict under the protocol in force (check.json) next to the one stop
    8's protocol gives from the same runs (verdict.previous_protocol, replicate 1), with each
    replicate's regime and plateau, and the counts of each verdict under both."""
    from collections import Counter
    from pathlib import Path
    from . import flow, verdict
    from .pipeline import runs_in_tree, sim_dir, unjudged_change, unjudged_difference
    from .records import ResultError, read_json, write_csv
    res = Path(args.results)
    profile = args.fidelity
    if profile is None:
        try:
            profile = _tree_profile(res, "--results")     # the tree's own
        except ValueError:
            profile = None                                # nothing judged yet: config.yaml's
    cfg = load(args, profile)
    k = cfg.analysis.verdict_measure.removesuffix("_corr")
    rows = []

    def runs(case):
        """Per-replicate is.json of the case's simulation, in seed order: the runs its case
        is.json was made of (a tree run with more replicates than config.yaml's profile)."""
        return [read_json(sim_dir(res, cfg, run) / "is.json") for run in runs_in_tree(cfg, res, cfg.sim_of[case])]

    def plateau(j):
        t0 = j[k].get("t0")
        return "-" if t0 is None else f"{j['revolution_series'][t0]:.1f}"

    for case in cfg.wet_cases():
        try:
            ck = read_json(res / case / "check.json")
            wet = read_json(res / case / "is.json")
        except ResultError:
            ck, wet = None, {}
        if ck is None or wet.get("profile") != cfg.fidelity:   # not judged yet under this profile
            rows.append({"case": case, "verdict": "pending", "old_verdict": "pending"})
            print(f"{case:>4}     pending (no check.json of profile {cfg.fidelity} yet)")
            continue
        row = {"case": case, "predicted": ck.get("predicted_phase"), "K": ck.get("replicates"),
               "verdict": ck["verdict"], "change_pct": ck.get("change_pct"), "change_sem": ck.get("change_sem"),
               "difference": ck.get("difference"), "difference_sem": ck.get("difference_sem")}
        if not ck.get("replicates"):                 # not simulated: unresolved, and why
            rows.append(row | {"old_verdict": "unresolved", "reason": ck.get("reason", "")})
            print(f"{case:>4} {row['predicted'] or '-':>2}  unresolved ({rows[-1]['reason']})")
            continue
        try:
            dry_runs, wet_runs = runs(cfg.cases[case].dry_partner), runs(case)
            dry = read_json(res / cfg.cases[case].dry_partner / "is.json")
        except ResultError as err:
            rows.append(row | {"verdict": "pending", "old_verdict": "pending", "reason": str(err)})
            print(f"{case:>4}     pending ({err})")
            continue
        old = verdict.previous_protocol(dry, wet, ck.get("predicted_phase"))
        # a case without a verdict still has a number: its change over the (too short) window,
        # shown beside, never used as a verdict
        row |= dict(zip(("change_unjudged", "change_unjudged_sem"),
                        unjudged_change(ck, cfg.analysis.verdict_measure)))
        row |= dict(zip(("difference_unjudged", "difference_unjudged_sem"),
                        unjudged_difference(ck, cfg.analysis.verdict_measure)))
        row |= {"N": wet.get("n_particles"), "wall_s": sum(j["wall_s"] for j in dry_runs + wet_runs),
                # each run's own length (a run is lengthened toward its plateau on its own)
                "revolutions_dry_wet": "/".join(",".join(f"{j['revolutions']:.1f}" for j in js)
                                                for js in (dry_runs, wet_runs)),
                "regime_dry_wet": "/".join(",".join(flow.regime_of(j["flow"])["regime"] for j in js)
                                           for js in (dry_runs, wet_runs)),
                # frames resting with the drum (flow.rest_fraction): the velocities' view of the regime
                "rest_dry_wet": "/".join(",".join(flow.rest_label(j["flow"].get("rest_fraction")) for j in js)
                                         for js in (dry_runs, wet_runs)),
                "plateau_rev_dry_wet": "/".join(",".join(plateau(j) for j in js) for js in (dry_runs, wet_runs)),
                "old_change_pct": old.get("change_pct"), "old_change_sem": old.get("change_sem"),
                "old_verdict": old["verdict"]}
        rows.append(row)
        f = lambda v: "" if v is None else f"{v:+.1f}"  # noqa: E731
        shown = (f"{f(row['change_pct']):>7} +- {row['change_sem'] or 0:5.1f} %" if row["change_pct"] is not None else
                 f"IS dry-wet {row['difference']:+.3f} +- {row['difference_sem'] or 0:.3f}" if row["difference"] is not None else
                 f"({f(row['change_unjudged'])} +- {row['change_unjudged_sem'] or 0:.1f} %)" if row["change_unjudged"] is not None
                 else f"(IS dry-wet {row['difference_unjudged']:+.3f} +- {row['difference_unjudged_sem'] or 0:.3f})"
                 if row["difference_unjudged"] is not None else "      -")
        print(f"{case:>4} {row['predicted'] or '-':>2}  new {shown:>17} "
              f"{row['verdict']:<16} old {f(row['old_change_pct']):>7} +- {row['old_change_sem'] or 0:5.1f} % "
              f"{row['old_verdict']:<13} regime {row['regime_dry_wet']} (rest {row['rest_dry_wet']}), plateau at {row['plateau_rev_dry_wet']} of "
              f"{row['revolutions_dry_wet']} rev, "
              f"K={row['K']}, N={row['N']}, engine wall {row['wall_s'] / 60:.0f} min (dry and wet runs)")
    for label, key in (("now", "verdict"), ("stop 8's protocol", "old_verdict")):
        counts = Counter(r[key] for r in rows)
        print(f"{label}: " + ", ".join(f"{counts.get(v, 0)} {v}" for v in (*verdict.VERDICTS, "pending")))
    if args.csv and rows:
        write_csv(rows, args.csv, ["case", "predicted", "K", "N", "revolutions_dry_wet", "wall_s", "regime_dry_wet", "rest_dry_wet",
                                   "plateau_rev_dry_wet", "change_pct", "change_sem", "difference", "difference_sem", "verdict",
                                   "change_unjudged", "change_unjudged_sem", "difference_unjudged", "difference_unjudged_sem",
                                   "old_change_pct", "old_change_sem", "old_verdict", "reason"])
    return 0


def _unlock(args) -> int:
    from pathlib import Path
    from .locks import unlock_if_stale
    print(unlock_if_stale(Path(".")))
    return 0


def _report(args) -> int:
    """summary.csv and report.html again from a results tree of kept JSON (a run's own results/,
    or one committed under docs/results/ without its dumps), with every --beside tree's wet
    cases beside its own; --rejudge: every verdict shown judged again by this code, in memory
    (no tree's check.json is rewritten), onto a page of its own (--out). The profile is the
    tree's (its case is.json); a --fidelity that differs is refused. A final-state picture
    whose frames were not kept says so instead of being drawn."""
    from pathlib import Path
    from . import pipeline, report
    res = Path(args.results)
    out = Path(args.out) if args.out else res
    try:
        profile = _tree_profile(res, "--results")
        if args.fidelity and args.fidelity != profile:
            raise ValueError(f"--results {res}: its cases are of profile {profile}, not --fidelity {args.fidelity}")
        if args.rejudge and out.resolve() == res.resolve():
            raise ValueError("--rejudge: the page's verdicts would differ from the tree's own check.json: "
                             "write it elsewhere with --out DIR")
        beside = [_beside_tree(args, spec) for spec in args.beside or []]
        labels = [b[0] for b in beside]
        if len(set(labels)) < len(labels):
            raise ValueError(f"--beside: two trees labelled alike ({', '.join(labels)}): name them DIR=LABEL")
        if any(b[2].resolve() == res.resolve() for b in beside):
            raise ValueError(f"--beside: {res} is the page's own tree")
    except ValueError as err:
        print(err, file=sys.stderr)
        return 2
    cfg = load(args, profile)
    missing = [str(res / c / f) for c in cfg.cases for f in ("is.json", "phase.json")
               if not (res / c / f).is_file()] + [str(res / c / "check.json") for c in cfg.wet_cases()
                                                   if not (res / c / "check.json").is_file()]
    if missing:
        print(f"{res}: not every case is finished ({len(missing)} files missing, first {missing[0]}); "
              "run snakemake all first, or show this tree with --beside beside a complete one", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    pipeline.summary(cfg, res, out / "summary.csv", args.rejudge)
    report.build(cfg, res, out / "summary.csv", out / "report.html", beside, args.rejudge)
    print(f"{out / 'summary.csv'}\n{out / 'report.html'}" + (f"\n{out / 'beside.csv'}" if beside else ""))
    return 0


def _tree_profile(tree, flag: str) -> str:
    """The profile of a results tree: the one its case is.json files (a `case` key: not a run's
    own is.json) name; ValueError (one line) for a folder that is none, or holds several."""
    from pathlib import Path
    from .records import ResultError, read_json
    tree = Path(tree)
    if not tree.is_dir():
        raise ValueError(f"{flag} {tree}: no such folder")
    profiles = set()
    for f in sorted(tree.glob("*/is.json")):
        try:
            j = read_json(f)
        except ResultError:
            continue
        if "case" in j and "profile" in j:
            profiles.add(j["profile"])
    if len(profiles) != 1:
        raise ValueError(f"{flag} {tree}: {'no case is.json (a results tree holds <case>/is.json)' if not profiles else 'cases of profiles ' + ', '.join(sorted(profiles))}"
                         " (one results tree of one profile expected)")
    return profiles.pop()


def _beside_tree(args, spec: str):
    """--beside DIR[=LABEL]: a results tree (its profile read from its cases' is.json) to show
    beside the report's own; the label defaults to the profile and the folder's name."""
    from pathlib import Path
    folder, _, label = spec.partition("=")
    profile = _tree_profile(folder, "--beside")
    return (label or f"{profile} ({Path(folder).name})", load(args, profile), Path(folder))


def _remeasure(args) -> int:
    """Every finished run of a results tree measured again by this code, its verdicts, summary
    and report rebuilt, no simulation (pipeline.remeasure)."""
    from pathlib import Path
    from . import pipeline, report
    from .records import ResultError
    cfg = load(args, args.fidelity)
    res = Path(args.results)
    try:
        pipeline.remeasure(cfg, res)
    except ResultError as err:
        print(err, file=sys.stderr)
        return 2
    report.build(cfg, res, res / "summary.csv", res / "report.html")
    print(f"{res / 'summary.csv'}\n{res / 'report.html'}")
    return 0


def _equivalence(args) -> int:
    """Two run folders of the same scenes, two contact kernels: per sim and measure the replicate
    means, their difference and whether it is within the verdict's n sigma (granmix/equivalence)."""
    from pathlib import Path
    from . import equivalence
    from .records import write_csv, write_text
    cfg = load(args)
    try:
        rows = equivalence.compare_folders(Path(args.reference), Path(args.candidate), args.sims,
                                           cfg.analysis.verdict_sigma, args.from_fraction)
    except FileNotFoundError as err:
        print(f"equivalence: {err}", file=sys.stderr)
        return 2
    table = equivalence.markdown(rows, (args.labels[0], args.labels[1]))
    print(table, end="")
    if args.csv:
        write_csv(rows, args.csv)
    if args.md:
        write_text(args.md, table)
    bad = [f"{r['sim']} {r['measure']}" for r in rows if not r["equivalent"]]
    z = rows[0]["z"] if rows else 0.0
    print(f"(each difference held to {z:.2f} combined uncertainties: the {cfg.analysis.verdict_sigma:g}-sigma rate "
          f"for the whole table of {len(args.sims)} x {len(equivalence.MEASURES)} comparisons)")
    print("equivalent on every measure" if not bad else f"NOT equivalent: {', '.join(bad)}")
    return 0 if not bad else 1


def main(argv=None) -> int:
    ap = _Parser(prog="granmix")
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("classify", help="Li & McCarthy phase of a case or of any pair")
    c.add_argument("case", nargs="?")
    _config_args(c)
    for k, unit in (("R1", "mm"), ("R2", "mm"), ("rho1", "g/cm^3"), ("rho2", "g/cm^3"),
                    ("theta1", "deg"), ("theta2", "deg")):
        c.add_argument(f"--{k}", type=float, help=unit)
    c.add_argument("--gamma", type=float, default=None,
                   help=f"surface tension, N/m (Bond numbers only; default {GAMMA})")
    e = sub.add_parser("estimate", help="particle counts and serial cost of a profile")
    _config_args(e)
    e.add_argument("--fidelity", default=None)
    e.add_argument("--study", default=None, help="every run of this study (config.yaml section) instead")
    e.add_argument("--csv", default=None, help="the rows as csv (a profile's simulations, or with --study its runs)")
    e.add_argument("--results", default="results",
                   help="the results tree whose machine_speed.json (granmix probe) sets this machine's speed")
    pb = sub.add_parser("probe", help="time one fixed short deck here: this machine's speed for `estimate`")
    pb.add_argument("--results", default="results", help="where machine_speed.json is written")
    pb.add_argument("--repeats", type=int, default=None, help="runs of the probe (default 7; the fastest counts)")
    st = sub.add_parser("status", help="done / running / waiting / failed for every case")
    _config_args(st)
    st.add_argument("--fidelity", default=None)
    st.add_argument("--results", default="results")
    fl = sub.add_parser("floor", help="floor-corrected IS of each case's start and of its shuffled (mixed) bed")
    _config_args(fl)
    fl.add_argument("--fidelity", default=None)
    fl.add_argument("--frames", type=int, default=20, help="shuffled frames averaged")
    fl.add_argument("--csv", default=None)
    pr = sub.add_parser("protocols", help="each wet verdict under the current and the previous protocol")
    _config_args(pr)
    pr.add_argument("--fidelity", default=None)
    pr.add_argument("--results", default="results")
    pr.add_argument("--csv", default=None)
    rp = sub.add_parser("report", help="summary.csv and report.html again from a results tree of kept JSON")
    _config_args(rp)
    rp.add_argument("--fidelity", default=None)
    rp.add_argument("--results", default="results", help="the results tree (default: results)")
    rp.add_argument("--beside", action="append", metavar="DIR[=LABEL]",
                    help="another results tree (e.g. a profile with a cohesion rule) whose wet cases the page "
                         "shows beside its own; repeatable")
    rp.add_argument("--rejudge", action="store_true",
                    help="judge every verdict shown again by this code (in memory: check.json files untouched); "
                         "needs --out")
    rp.add_argument("--out", default=None, metavar="DIR",
                    help="write summary.csv, report.html, beside.csv and figures/ here (default: the tree)")
    rm = sub.add_parser("remeasure", help="measure a results tree's finished runs again with this code, "
                        "then its verdicts, summary and report (no simulation)",
                        description="Every finished run of a results tree (its dumps kept) measured again by this "
                                    "code, then its case files, verdicts, summary.csv and report.html, without "
                                    "simulating: for runs whose deck came from other code (README: Outputs).")
    _config_args(rm)
    rm.add_argument("--fidelity", default=None, help="the profile the tree was made with (default: config.yaml's)")
    rm.add_argument("--results", default="results", help="the results tree (default: results)")
    eq = sub.add_parser("equivalence", help="two contact kernels on the same scenes: same IS, surface angle, "
                                            "wall following within n sigma?")
    _config_args(eq)
    eq.add_argument("--reference", required=True, help="folder of runs (<sim>, <sim>+r2, ...), e.g. pair granular")
    eq.add_argument("--candidate", required=True, help="folder of the same runs with the other kernel")
    eq.add_argument("--sims", nargs="+", required=True)
    eq.add_argument("--from-fraction", type=float, default=0.5, help="window: the run from this fraction on")
    eq.add_argument("--labels", nargs=2, default=["reference", "candidate"])
    eq.add_argument("--csv", default=None)
    eq.add_argument("--md", default=None)
    sub.add_parser("unlock", help="remove the snakemake lock a killed run left (only if none is alive here)")
    args = ap.parse_args(argv)
    try:
        return _run(args)
    except BrokenPipeError:                # `granmix ... | head`: the reader has what it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


def _run(args) -> int:
    try:
        return {"classify": _classify, "estimate": _estimate, "status": _status, "probe": _probe,
                "unlock": _unlock, "floor": _floor, "protocols": _protocols,
                "report": _report, "remeasure": _remeasure, "equivalence": _equivalence}[args.cmd](args)
    except ConfigError as err:
        print(named_after(err, getattr(args, "config_files", [])), file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
