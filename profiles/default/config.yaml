# Snakemake's workflow profile (read automatically from profiles/default next to the Snakefile).
# A killed run leaves its outputs marked incomplete; granmix's simulate resumes them from their
# checkpoints and keeps finished runs, so rerunning incomplete jobs is always safe here.
rerun-incomplete: true
# Every job runs as a thread of this Snakemake process. Otherwise each `run:` job is spawned as a
# new `python -m snakemake --target-jobs ...`, which imports Snakemake and its plugins and parses,
# validates and builds the workflow again: 3 s of CPU per job, and 12 s where a SLURM client is
# installed without a reachable controller (the slurm plugin asks `scontrol` at import). With
# ~110 jobs of seconds each in `all` that was most of the gap between the makespan and
# core-seconds / 2. The jobs' own output still goes to each job's log (granmix.pipeline.step_log).
force-use-threads: true
