# The studies around a base profile (granmix/accuracy.py): `snakemake -j2 accuracy` (the
# fidelity ladder), `snakemake -j2 switches` (the paper's deviations, each alone) and
# `snakemake -j2 cohesion` (full cohesion against the scaling rule, judged on the flow regime)
# and `snakemake -j2 engines` (the same scenes on every engine). Lookups: rules/common.smk.
rule study_table:
    """A study's ladder: every point's verdict, IS and cost, and its error against the finest."""
    input:
        lambda w: study_targets(w.study),
    output:
        # captions are relative to this file (rules/)
        csv=in_report("results/{study}/ladder.csv", caption="../report/study_table.rst", category="Studies",
                      subcategory="{study}"),
        md=in_report("results/{study}/ladder.md", caption="../report/study_table.rst", category="Studies",
                     subcategory="{study}"),
        png=in_report("results/{study}/pareto.png", caption="../report/study_table.rst", category="Studies",
                      subcategory="{study}"),
    log:
        rule_log("study_table", "study"),
    run:
        logged(log, study_tables, wildcards.study, output)


rule accuracy:
    """What each fidelity knob costs in time and changes in the verdicts."""
    input:
        rules.study_table.output.csv.format(study="accuracy"),


rule switches:
    """What each of the DEM's deviations from the paper's model changes, each alone."""
    input:
        rules.study_table.output.csv.format(study="switches"),


rule cohesion:
    """Full cohesion against the scaling rule, chosen by the flow regime."""
    input:
        rules.study_table.output.csv.format(study="cohesion"),


rule study_prepare:
    """Deck and initial packing of one run of one study point."""
    priority: lambda w: engine_priority(STUDY_SCENES[w.study][(w.point, w.sim)])
    output:
        data="results/{study}/{point}/sims/{sim}/data.init",
        scene="results/{study}/{point}/sims/{sim}/scene.json",
    log:
        rule_log("study_prepare", "study", "point", "sim"),
    params:
        digest=lambda w: STUDY_SCENES[w.study][(w.point, w.sim)].digest(),
    run:
        study_step("prepare", wildcards, log[0])


rule study_simulate:
    """One run of a study point; a tripped guard is recorded as the point's finding."""
    priority: lambda w: engine_priority(STUDY_SCENES[w.study][(w.point, w.sim)])  # longest first
    output:
        dump=f"results/{{study}}/{{point}}/sims/{{sim}}/{pipeline.DUMP}",
        run="results/{study}/{point}/sims/{sim}/run.json",
    input:
        rules.study_prepare.output,
    log:
        rule_log("study_simulate", "study", "point", "sim"),
    threads: lambda w: STUDY_SCENES[w.study][(w.point, w.sim)].mpi_ranks
    params:
        # as simulate's (Snakefile): only a point whose profile lengthens runs has a stopping rule
        stopping=lambda w: (pipeline.stopping_digest(STUDY_POINTS[w.study][w.point].cfg)
                            if STUDY_SCENES[w.study][(w.point, w.sim)].lengthens else ""),
    resources:
        runtime=lambda w: cost.runtime_minutes(STUDY_SCENES[w.study][(w.point, w.sim)]),
        mem_mb=lambda w: cost.memory_mb(STUDY_SCENES[w.study][(w.point, w.sim)]),
        tasks=lambda w: STUDY_SCENES[w.study][(w.point, w.sim)].mpi_ranks,
        cpus_per_task=1,
    run:
        study_step("simulate", wildcards, log[0], threads)


rule study_measure:
    """IS, flow and their statistics of one run of a study point (or the guard that refused it)."""
    priority: ANALYSIS_PRIORITY
    output:
        "results/{study}/{point}/sims/{sim}/is.json",
    input:
        rules.study_simulate.output,
    log:
        rule_log("study_measure", "study", "point", "sim"),
    params:
        settings=ANALYSIS,
        measure_rule=pipeline.MEASURE_RULE,
    run:
        study_step("measure", wildcards, log[0], out=output[0])


rule engines_table:
    """The same scenes on every engine: IS, flow, cost and verdicts side by side, and agreement."""
    input:
        lambda w: study_targets("engines"),
    output:
        csv=in_report("results/engines/engines.csv", caption="../report/engines_table.rst", category="Engines"),
        agreement=in_report("results/engines/agreement.csv", caption="../report/engines_table.rst",
                            category="Engines"),
        md=in_report("results/engines/engines.md", caption="../report/engines_table.rst", category="Engines"),
    log:
        rule_log("engines_table"),
    run:
        logged(log, engines_tables, output)


rule engines:
    """4c/4i and 5a/5b on LAMMPS and on LIGGGHTS (config.yaml: engines)."""
    input:
        rules.engines_table.output.csv,
