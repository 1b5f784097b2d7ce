# The fidelity ladder (granmix/accuracy.py): `snakemake -j2 accuracy`.
from granmix import accuracy

ACC_ROOT = Path("results/accuracy")
if CFG.accuracy is not None:
    try:
        ACC = accuracy.points(RAW, CFG)
        ACC_SCENES = accuracy.scenes(ACC)
        for _scene in ACC_SCENES.values():
            check_fits(_scene)
        ACC_RUNS = accuracy.runs(ACC, ACC_SCENES)
    except (ConfigError, PackingError, ValueError) as err:
        sys.stderr.write(f"{err}\n")
        sys.exit(1)
else:
    ACC, ACC_SCENES, ACC_RUNS = {}, {}, {}
ACC_TARGETS = sorted(set(ACC_RUNS.values()))


def acc_dir(w):
    return str(ACC_ROOT / w.point / "sims" / w.sim)


rule accuracy:
    input:
        [f"results/accuracy/{p}/sims/{s}/is.json" for p, s in ACC_TARGETS],
    output:
        csv="results/accuracy/ladder.csv",
        md="results/accuracy/ladder.md",
        png="results/accuracy/pareto.png",
    run:
        accuracy.build(ACC, ACC_RUNS, ACC_ROOT, Path(output.csv), Path(output.md), Path(output.png),
                       ACC_SCENES)


rule accuracy_prepare:
    output:
        deck="results/accuracy/{point}/sims/{sim}/in.lammps",
        data="results/accuracy/{point}/sims/{sim}/data.init",
        scene="results/accuracy/{point}/sims/{sim}/scene.json",
    params:
        digest=lambda w: ACC_SCENES[(w.point, w.sim)].digest(),
    run:
        pipeline.prepare(ACC[wildcards.point].cfg, wildcards.sim, acc_dir(wildcards))


rule accuracy_simulate:
    output:
        dump="results/accuracy/{point}/sims/{sim}/dump.txt",
        run="results/accuracy/{point}/sims/{sim}/run.json",
    input:
        rules.accuracy_prepare.output,
    threads: lambda w: ACC_SCENES[(w.point, w.sim)].mpi_ranks
    run:
        accuracy.simulate_or_record(acc_dir(wildcards), label=f"accuracy {wildcards.point} {wildcards.sim}",
                                    ranks=threads)


rule accuracy_measure:
    priority: 50
    output:
        "results/accuracy/{point}/sims/{sim}/is.json",
    input:
        rules.accuracy_simulate.output,
    params:
        settings=ANALYSIS,
    run:
        accuracy.measure_or_record(ACC[wildcards.point].cfg, acc_dir(wildcards), output[0])
