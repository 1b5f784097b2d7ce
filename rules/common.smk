# Config, validated once at parse time, and the case -> simulation lookups.
#
# One invocation, one config: the main Snakemake process reads config.yaml (or the files of
# --configfile, merged in Snakemake's way, then --config overrides), validates it and freezes it
# into a snapshot named by its digest. Jobs run as threads of this process (profiles/default:
# force-use-threads) and use CFG as parsed; a job Snakemake spawns instead (a cluster's job, or a
# profile without threads re-parses this file in a subprocess) inherits GRANMIX_CONFIG_SNAPSHOT
# and reads that snapshot, so editing config.yaml while a workflow runs changes nothing in it.
import json
import os
import sys
from pathlib import Path

from snakemake.exceptions import WorkflowError
from snakemake.utils import validate

from granmix.config import SCHEMA_PATH, ConfigError, load_workflow, named_after, parse as parse_config
from granmix.packing import PackingError, check_fits
from granmix.scene import derive, not_simulated
from granmix import accuracy, cost, crossengine, pipeline, provenance, report
from granmix.config import STUDIES
from granmix.engines import NAMES as ENGINE_NAMES

SNAPSHOT_ENV = "GRANMIX_CONFIG_SNAPSHOT"

_files = []                 # the config files merged (named in a config error)
try:
    _snap = os.environ.get(SNAPSHOT_ENV)
    if _snap and not Path(_snap).is_file():
        # a spawned job whose snapshot vanished: never fall back on the live config.yaml
        raise ConfigError(f"{_snap}: the config snapshot of this workflow run is gone; rerun snakemake")
    if _snap:
        RAW = json.loads(Path(_snap).read_text())
    else:
        RAW, _files = load_workflow(workflow.config_settings.configfiles, dict(workflow.config_settings.config),
                               replace_default=workflow.config_settings.replace_workflow_config)
        _files += ["--config"] if set(workflow.config_settings.config) - {"config_file"} else []
    CFG = parse_config(RAW)
    # Snakemake's own check against the same JSON Schema (granmix/config.schema.yaml) that parse
    # took its ranges and defaults from: it passes wherever parse did, with one-line messages
    validate(RAW, str(SCHEMA_PATH), set_default=False)
    SCENES = {run: derive(CFG, run) for run in CFG.runs()}     # every replicate of every simulation
    for scene in SCENES.values():
        check_fits(scene)
    DIGEST = {sim: s.digest() for sim, s in SCENES.items()}
    # unresolved and never built (scene.not_simulated)
    SKIPPED = {sim: SCENES[sim].unresolved for sim in CFG.sims() if not_simulated(CFG, SCENES[sim])}
except (ConfigError, PackingError, ValueError, WorkflowError) as err:
    err = named_after(err, _files) if isinstance(err, ConfigError) else err
    sys.stderr.write(f"{' '.join(str(err).splitlines()[:2]) or type(err).__name__}\n")  # one line
    sys.exit(1)
if not _snap:
    os.environ[SNAPSHOT_ENV] = str(pipeline.freeze_config(RAW, Path(".snakemake") / "granmix"))

PROFILE = CFG.fidelity
CASES = list(CFG.cases)
WET = CFG.wet_cases()
RESULTS = Path("results")
# what each analysis output was computed with: a change reruns it (Snakemake's params trigger)
ANALYSIS = pipeline.settings_digest(CFG.analysis, CFG.guards, PROFILE)
# what a run's length is decided by (pipeline.lengthen): a change reruns simulate, which keeps the run
STOPPING = pipeline.stopping_digest(CFG)
# the code state provenance records: the one this process imported, not a commit made later
provenance.code_state()


# The order jobs start in. Engines longest first (priority = estimated engine core-minutes,
# granmix/cost.py), so that -jN does not end on one long simulation running alone; a job's
# prepare shares its priority (the longest's deck is written first). The analysis after an
# engine outranks every engine: seconds of work, and results appear as soon as they can.
ANALYSIS_PRIORITY = 10 ** 6


def engine_priority(scene):
    return 1 + int(cost.core_seconds(scene) / 60)


def sim_path(name):
    """Pattern of a file in a simulation folder of the configured profile:
    results/sims/{profile}/{engine}/{sim}, so that no profile or engine touches another's."""
    return str(pipeline.sims_root(RESULTS, PROFILE, "{engine}") / "{sim}" / name)


def sim_dir(w):
    """The simulation folder a job's wildcards name; only under the engine the config gives it."""
    if w.engine != CFG.engine_of(w.sim):
        raise ConfigError(f"{w.sim} runs on {CFG.engine_of(w.sim)} under profile {PROFILE}, not {w.engine}: "
                          f"ask for {run_path(w.sim, 'is.json')}")
    return pipeline.sims_root(RESULTS, PROFILE, w.engine) / w.sim


def logged(log, step, *args):
    """Call a rule's step with its log (pipeline.step_log) named by the step."""
    with pipeline.step_log(log[0], step.__name__):
        step(*args)


def sim_step(step, w, log, threads=1, out=None):
    """prepare, simulate or measure one simulation of `all`, logged (the rules' bodies). simulate
    runs on as many MPI ranks as cores Snakemake granted (-j1 caps a 2-rank profile at 1)."""
    with pipeline.step_log(log, f"{step} {w.sim} on {w.engine}" + (f", {threads} rank(s)" if threads > 1 else "")):
        if step == "prepare":
            pipeline.prepare(CFG, w.sim, sim_dir(w))
        elif step == "simulate":
            pipeline.simulate(sim_dir(w), f"simulation {w.sim} (profile {PROFILE})", threads, CFG)
        else:
            pipeline.measure(CFG, sim_dir(w), out)


def run_path(run, name):
    """A file of one run (a simulation's replicate) under its engine's folder."""
    return str(pipeline.sim_dir(RESULTS, CFG, run) / name)


def sim_of(w):
    return CFG.sim_of[w.case]


def sim_is(w):
    """is.json of every replicate of the case's simulation, in seed order."""
    if sim_of(w) in SKIPPED:
        return []                     # unresolved: case_is records why, nothing is simulated
    return [run_path(run, "is.json") for run in CFG.replicates(sim_of(w))]


def partner_is(w):
    return f"results/{CFG.cases[w.case].dry_partner}/is.json"


wildcard_constraints:
    study="|".join(STUDIES),
    case="[A-Za-z0-9_.-]+",
    sim="[A-Za-z0-9_.+-]+",   # a simulation, or replicate k of it: 4c+r2
    engine="|".join(ENGINE_NAMES),
    point="[^/]+",   # generated from knob values (e.g. youngs_modulus_Pa-2e+06)


# ---- the studies (rules/studies.smk): their points, scenes and which run simulates each
STUDY_POINTS, STUDY_SCENES, STUDY_RUNS = {}, {}, {}
try:
    for _name in CFG.studies:
        STUDY_POINTS[_name] = accuracy.points(RAW, CFG, _name)
        STUDY_SCENES[_name] = accuracy.scenes(STUDY_POINTS[_name])
        STUDY_RUNS[_name] = accuracy.runs(STUDY_POINTS[_name], STUDY_SCENES[_name])
        for _key in STUDY_RUNS[_name]:          # every scene that is built must fit its drum
            check_fits(STUDY_SCENES[_name][_key])
except (ConfigError, PackingError, ValueError) as err:
    sys.stderr.write(f"{named_after(err, _files) if isinstance(err, ConfigError) else err}\n")
    sys.exit(1)


def study_targets(study):
    """is.json of every run the study really simulates (shared scenes once)."""
    if study not in STUDY_POINTS:
        raise ConfigError(f"config.yaml: {study}: no such section; the `{study}` target needs one")
    return [f"results/{study}/{p}/sims/{s}/is.json" for p, s in sorted(set(STUDY_RUNS.get(study, {}).values()))]


def study_dir(w):
    return str(Path("results") / w.study / w.point / "sims" / w.sim)


def study_step(step, w, log, threads=1, out=None):
    """prepare, simulate or measure one run of a study point, logged (the study rules' bodies)."""
    label = f"{w.study} {w.point} {w.sim}"
    cfg = STUDY_POINTS[w.study][w.point].cfg
    with pipeline.step_log(log, f"{step} {label}"):
        if step == "prepare":
            pipeline.prepare(cfg, w.sim, study_dir(w))
        elif step == "simulate":
            accuracy.simulate_or_record(study_dir(w), label, threads, cfg)
        else:
            accuracy.measure_or_record(cfg, study_dir(w), out)


def study_tables(study, output):
    accuracy.build(STUDY_POINTS[study], STUDY_RUNS[study], Path("results") / study, Path(output.csv),
                   Path(output.md), Path(output.png), STUDY_SCENES[study])


def engines_tables(output):
    crossengine.build(STUDY_POINTS["engines"], STUDY_RUNS["engines"], Path("results") / "engines",
                      Path(output.csv), Path(output.md))


def rule_log(rule, *wildcards):
    """The log of one job: results/logs/{profile}/{rule}/{wildcards}.log (what ran, how long,
    its error); a study's jobs name the study among their wildcards."""
    return str(Path("results") / "logs" / PROFILE / rule / ("-".join(f"{{{w}}}" for w in wildcards) or rule)) + ".log"
