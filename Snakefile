# granmix workflow: config.yaml -> decks -> engine (LAMMPS or LIGGGHTS) -> IS -> verdicts.
#   snakemake -j2 all                       every case, profile from config.yaml
#   snakemake -j2 all --config fidelity=smoke
#   snakemake -j2 results/4h/is.json        one case's chain only
include: "rules/common.smk"
report: "report/workflow.rst"

# Snakemake's report() flag (`snakemake --report`): the name `report` is granmix.report here
from snakemake.io import report as in_report

# seconds of work each: never sent to a cluster's queue
localrules: all, prepare, measure, case_is, phase, check, summary, report, study_table, accuracy, switches, cohesion, study_prepare, study_measure, engines_table, engines


rule all:
    """Every case of Table I, dry and wet: IS, phase, verdicts, summary and report."""
    input:
        expand("results/{case}/is.json", case=CASES),
        expand("results/{case}/phase.json", case=CASES),
        expand("results/{case}/check.json", case=WET),
        "results/summary.csv",
        "results/report.html",


include: "rules/studies.smk"


rule prepare:
    """Deck, initial packing and scene.json of one simulation, for its engine."""
    priority: lambda w: engine_priority(SCENES[w.sim])
    output:
        data=sim_path("data.init"),
        scene=sim_path("scene.json"),
    log:
        rule_log("prepare", "engine", "sim"),
    params:
        # reruns when anything that reaches the deck changes (not on every config edit)
        digest=lambda w: DIGEST[w.sim],
    run:
        sim_step("prepare", wildcards, log[0])


rule simulate:
    """Run the engine (resuming a killed run); dump.txt.gz and run.json only after a complete run."""
    priority: lambda w: engine_priority(SCENES[w.sim])  # longest first
    output:
        dump=sim_path(pipeline.DUMP),
        run=sim_path("run.json"),
    input:
        rules.prepare.output,
    # the rule's log, outside the simulation folder: Snakemake deletes a job's log before it
    # reruns it, and the engine's own logs there price a killed call and show progress (status)
    log:
        rule_log("simulate", "engine", "sim"),
    threads: lambda w: SCENES[w.sim].mpi_ranks  # serial unless the profile asks for MPI ranks
    params:
        # a run lengthened toward its plateau stops by the analysis' plateau test: a change of
        # that test reruns the job (it keeps the run, and lengthens it if the test now asks)
        stopping=lambda w: STOPPING if SCENES[w.sim].lengthens else "",
    resources:
        # what a cluster scheduler is asked for, from the cost model (granmix/cost.py)
        runtime=lambda w: cost.runtime_minutes(SCENES[w.sim]),
        mem_mb=lambda w: cost.memory_mb(SCENES[w.sim]),
        tasks=lambda w: SCENES[w.sim].mpi_ranks,
        cpus_per_task=1,            # one core per MPI rank (threads above books them locally)
    run:
        sim_step("simulate", wildcards, log[0], threads)  # as many MPI ranks as cores granted


rule measure:
    """Per-frame IS, surface angle and wall following of one run; their plateau statistics."""
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        sim_path("is.json"),
    input:
        rules.simulate.output,
    log:
        rule_log("measure", "engine", "sim"),
    params:
        settings=ANALYSIS,
        measure_rule=pipeline.MEASURE_RULE,
    run:
        sim_step("measure", wildcards, log[0], out=output[0])


rule case_is:
    """A case's IS: every replicate of its simulation (cases of the same physics share one)."""
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        "results/{case}/is.json",
    input:
        sim_is,
    log:
        rule_log("case_is", "case"),
    params:
        settings=ANALYSIS,
        sim=sim_of,
    run:
        logged(log, pipeline.case_is, CFG, wildcards.case, list(input), output[0], SCENES[params.sim].unresolved)


rule phase:
    """The classifier's phase (M or E) of a wet case, with its Bond and Reynolds numbers."""
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        "results/{case}/phase.json",
    log:
        rule_log("phase", "case"),
    params:
        case=lambda w: repr(CFG.cases[w.case]),
    run:
        logged(log, pipeline.phase_json, CFG, wildcards.case, output[0])


rule check:
    """The verdict of a wet case against its dry partner and the predicted phase."""
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        "results/{case}/check.json",
    input:
        wet="results/{case}/is.json",
        dry=partner_is,
        phase="results/{case}/phase.json",
    log:
        rule_log("check", "case"),
    params:
        settings=ANALYSIS,
        judge_rule=pipeline.JUDGE_RULE,
        case=lambda w: repr(CFG.cases[w.case]),
    run:
        logged(log, pipeline.check, CFG, wildcards.case, input.wet, input.dry, input.phase, output[0])


rule summary:
    """One row per case: classifier numbers, IS dry and wet, change, verdict, cost."""
    output:
        in_report("results/summary.csv", caption="report/summary.rst", category="Verdicts"),
    input:
        expand("results/{case}/is.json", case=CASES),
        expand("results/{case}/phase.json", case=CASES),
        expand("results/{case}/check.json", case=WET),
    log:
        rule_log("summary"),
    params:
        settings=ANALYSIS,
        cases=repr(CFG.cases),
    run:
        logged(log, pipeline.summary, CFG, RESULTS, output[0])


rule report:
    """results/report.html: phase diagrams, verdicts, snapshots and IS series on one page."""
    output:
        in_report("results/report.html", caption="report/report.rst", category="Verdicts"),
    input:
        rules.summary.output,
        rules.summary.input,
        [run_path(s, pipeline.DUMP) for s in CFG.sims() if s not in SKIPPED],
    log:
        rule_log("report"),
    params:
        settings=ANALYSIS,
    run:
        logged(log, report.build, CFG, RESULTS, Path(input[0]), Path(output[0]))
