# granmix workflow: config.yaml -> decks -> engine (LAMMPS or LIGGGHTS) -> IS -> verdicts.
#   snakemake -j2 all                       every case, profile from config.yaml
#   snakemake -j2 all --config fidelity=smoke
#   snakemake -j2 results/4h/is.json        one case's chain only
include: "rules/common.smk"


rule all:
    input:
        expand("results/{case}/is.json", case=CASES),
        expand("results/{case}/phase.json", case=CASES),
        expand("results/{case}/check.json", case=WET),
        "results/summary.csv",
        "results/report.html",


include: "rules/studies.smk"


rule prepare:
    priority: lambda w: engine_priority(SCENES[w.sim])
    output:
        data=sim_path("data.init"),
        scene=sim_path("scene.json"),
    params:
        # reruns when anything that reaches the deck changes (not on every config edit)
        digest=lambda w: DIGEST[w.sim],
    run:
        pipeline.prepare(CFG, wildcards.sim, sim_dir(wildcards))


rule simulate:
    priority: lambda w: engine_priority(SCENES[w.sim])  # longest first
    output:
        dump=sim_path("dump.txt"),
        run=sim_path("run.json"),
    input:
        rules.prepare.output,
    # no `log:` here: Snakemake deletes a job's log before it reruns it, and the engine's log is what
    # prices a killed engine call (progress.json) and shows its progress (status)
    threads: lambda w: SCENES[w.sim].mpi_ranks  # serial unless the profile asks for MPI ranks
    run:
        # as many MPI ranks as cores Snakemake granted (-j1 caps a 2-rank profile at 1)
        pipeline.simulate(sim_dir(wildcards), label=f"simulation {wildcards.sim} (profile {PROFILE})",
                          ranks=threads)


rule measure:
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        sim_path("is.json"),
    input:
        rules.simulate.output,
    params:
        settings=ANALYSIS,
    run:
        pipeline.measure(CFG, sim_dir(wildcards), output[0])


rule case_is:
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        "results/{case}/is.json",
    input:
        sim_is,
    params:
        settings=ANALYSIS,
        sim=sim_of,
    run:
        pipeline.case_is(CFG, wildcards.case, list(input), output[0], SCENES[sim_of(wildcards)].unresolved)


rule phase:
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        "results/{case}/phase.json",
    params:
        case=lambda w: repr(CFG.cases[w.case]),
    run:
        pipeline.phase_json(CFG, wildcards.case, output[0])


rule check:
    priority: ANALYSIS_PRIORITY  # seconds of work: run before the next engine starts
    output:
        "results/{case}/check.json",
    input:
        wet="results/{case}/is.json",
        dry=partner_is,
        phase="results/{case}/phase.json",
    params:
        settings=ANALYSIS,
        case=lambda w: repr(CFG.cases[w.case]),
    run:
        pipeline.check(CFG, wildcards.case, input.wet, input.dry, input.phase, output[0])


rule summary:
    output:
        "results/summary.csv",
    input:
        expand("results/{case}/is.json", case=CASES),
        expand("results/{case}/phase.json", case=CASES),
        expand("results/{case}/check.json", case=WET),
    params:
        settings=ANALYSIS,
        cases=repr(CFG.cases),
    run:
        pipeline.summary(CFG, RESULTS, output[0])


rule report:
    output:
        "results/report.html",
    input:
        rules.summary.output,
        rules.summary.input,
        [run_path(s, "dump.txt") for s in CFG.sims() if s not in SKIPPED],
    params:
        settings=ANALYSIS,
    run:
        from granmix import report

        report.build(CFG, RESULTS, Path(input[0]), Path(output[0]))
