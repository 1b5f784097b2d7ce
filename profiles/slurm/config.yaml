# Snakemake profile for a SLURM cluster (the snakemake-executor-plugin-slurm, `pip install -e
# '.[cluster]'`): `snakemake --profile profiles/slurm all`. Each simulation is one job sized by
# its `resources:` (granmix/cost.py: runtime, mem_mb, tasks = its MPI ranks, launched by srun);
# the light rules run where snakemake runs (localrules). Set your cluster's account and
# partition here (these are those of cluster/slurm-up.sh, the one-node cluster of the tests).
executor: slurm
jobs: 8
latency-wait: 30
rerun-incomplete: true
# the light rules run as threads of this process, as in profiles/default (why: there)
force-use-threads: true
default-resources:
  slurm_account: granmix
  slurm_partition: main
  runtime: 30
  mem_mb: 1000
  nodes: 1
