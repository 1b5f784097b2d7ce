# The studies around a base profile (granmix/accuracy.py): `snakemake -j2 accuracy` (the
# fidelity ladder), `snakemake -j2 switches` (the paper's deviations, each alone) and
# `snakemake -j2 cohesion` (full cohesion against the scaling rule, judged on the flow regime).
from granmix import accuracy
from granmix.config import STUDIES

wildcard_constraints:
    study="|".join(STUDIES),

STUDY_POINTS, STUDY_SCENES, STUDY_RUNS = {}, {}, {}
try:
    for _name in CFG.studies:
        STUDY_POINTS[_name] = accuracy.points(RAW, CFG, _name)
        STUDY_SCENES[_name] = accuracy.scenes(STUDY_POINTS[_name])
        STUDY_RUNS[_name] = accuracy.runs(STUDY_POINTS[_name], STUDY_SCENES[_name])
        for _key in STUDY_RUNS[_name]:          # every scene that is built must fit its drum
            check_fits(STUDY_SCENES[_name][_key])
except (ConfigError, PackingError, ValueError) as err:
    sys.stderr.write(f"{err}\n")
    sys.exit(1)


def study_targets(study):
    """is.json of every run the study really simulates (shared scenes once)."""
    if study not in STUDY_POINTS:
        raise ConfigError(f"config.yaml: {study}: no such section; the `{study}` target needs one")
    return [f"results/{study}/{p}/sims/{s}/is.json" for p, s in sorted(set(STUDY_RUNS.get(study, {}).values()))]


def study_dir(w):
    return str(Path("results") / w.study / w.point / "sims" / w.sim)


def study_build(study, output):
    accuracy.build(STUDY_POINTS[study], STUDY_RUNS[study], Path("results") / study, Path(output.csv),
                   Path(output.md), Path(output.png), STUDY_SCENES[study])


rule study_table:
    input:
        lambda w: study_targets(w.study),
    output:
        csv="results/{study}/ladder.csv",
        md="results/{study}/ladder.md",
        png="results/{study}/pareto.png",
    run:
        study_build(wildcards.study, output)


rule accuracy:
    input:
        rules.study_table.output.csv.format(study="accuracy"),


rule switches:
    input:
        rules.study_table.output.csv.format(study="switches"),


rule cohesion:
    input:
        rules.study_table.output.csv.format(study="cohesion"),


rule study_prepare:
    priority: lambda w: engine_priority(STUDY_SCENES[w.study][(w.point, w.sim)])
    output:
        data="results/{study}/{point}/sims/{sim}/data.init",
        scene="results/{study}/{point}/sims/{sim}/scene.json",
    params:
        digest=lambda w: STUDY_SCENES[w.study][(w.point, w.sim)].digest(),
    run:
        pipeline.prepare(STUDY_POINTS[wildcards.study][wildcards.point].cfg, wildcards.sim, study_dir(wildcards))


rule study_simulate:
    priority: lambda w: engine_priority(STUDY_SCENES[w.study][(w.point, w.sim)])  # longest first
    output:
        dump="results/{study}/{point}/sims/{sim}/dump.txt",
        run="results/{study}/{point}/sims/{sim}/run.json",
    input:
        rules.study_prepare.output,
    threads: lambda w: STUDY_SCENES[w.study][(w.point, w.sim)].mpi_ranks
    run:
        accuracy.simulate_or_record(study_dir(wildcards),
                                    label=f"{wildcards.study} {wildcards.point} {wildcards.sim}", ranks=threads)


rule study_measure:
    priority: ANALYSIS_PRIORITY
    output:
        "results/{study}/{point}/sims/{sim}/is.json",
    input:
        rules.study_simulate.output,
    params:
        settings=ANALYSIS,
    run:
        accuracy.measure_or_record(STUDY_POINTS[wildcards.study][wildcards.point].cfg, study_dir(wildcards),
                                   output[0])


rule engines_table:
    input:
        lambda w: study_targets("engines"),
    output:
        csv="results/engines/engines.csv",
        agreement="results/engines/agreement.csv",
        md="results/engines/engines.md",
    run:
        from granmix import crossengine

        crossengine.build(STUDY_POINTS["engines"], STUDY_RUNS["engines"], Path("results") / "engines",
                          Path(output.csv), Path(output.md))


rule engines:
    input:
        rules.engines_table.output.csv,
