#!/bin/bash
# stop 19: 4c/4i and 5a/5b under profile long_bond with 4 packing seeds, in the worktree .runs/s24 at
# 3cd878d (long_bond's cap was 20 there; raised to 28 on the command line, as config.yaml now says)
cd .runs/s24 && PYTHONPATH=$PWD .venv/bin/snakemake -j2 results/4i/check.json results/5b/check.json \
  --config fidelity=long_bond 'profiles={"long_bond": {"replicates": 4, "revolutions_cap": 28.0}}'
# first launched with the cap at 20 (09:30), stopped at 10:03 when 4c seed 3 had reached 20 without a
# plateau, relaunched with 28 (runs in progress resumed from their checkpoints); the copy here:
# results/{4c,4i,5a,5b}/*.json and every finished run's is/run/scene.json
# 3a/3b (10:24-10:39), the same invocation with the target results/3b/check.json
# stop 20: the worktree moved to fe4bb48, then 4f, 4l and 7d with the same invocation (11:06-11:47,
# .runs/s25-run.sh: targets results/{4f,4l,7d}/check.json, cap 28 on the command line); then at
# 8e5a108 (the bed regime of flow.bed_regime, long_bond's cap 36 from config.yaml) every run
# measured again, the runs without a plateau lengthened toward 36, and every wet case judged
# (11:47-11:53, .runs/s27-run.sh):
#   git checkout 8e5a108 && PYTHONPATH=$PWD .venv/bin/snakemake -j2 results/{3b,4f,4i,4l,5b,7b,7d,4d,4g,4j}/check.json \
#     --config fidelity=long_bond 'profiles={"long_bond": {"replicates": 4}}'
# protocols.{txt,csv}: python -m granmix protocols --fidelity long_bond --results results (code of 8e5a108)
# copied here by .runs/keep-s27.sh (case JSON, protocols, every finished run's is/run/scene.json)
# stop 21: the 4b family, 4h first (the like-wetting pair, whose prediction does not depend on the
# unlike-pair contact-angle rule; chosen before any 4b-family verdict existed), in the same worktree
# at 8e5a108 (.runs/s29-run.sh; 13:45-15:12, then 4e and 4k started, resumable):
#   for c in 4h 4e 4k; do PYTHONPATH=$PWD .venv/bin/snakemake -j2 results/$c/check.json \
#     --config fidelity=long_bond 'profiles={"long_bond": {"replicates": 4}}'; done
# protocols.{txt,csv} (code of this stop), the copy (.runs/keep-s29.sh: keep-s27.sh, 4e/4k's lone
# phase.json dropped), cpu_use.csv: benchmarks/cpu_use.py --tree docs/results/long_bond_k4 --runs .runs/s24/results
# stop 22: 4e and 4k (the rest of the 4b family), resumed in the same worktree at 8e5a108, both targets
# in one snakemake call so that both cores stay busy (.runs/s30-run.sh; 16:17-17:32, 4e's runs begun at stop 21):
#   PYTHONPATH=$PWD .venv/bin/snakemake -j2 results/4e/check.json results/4k/check.json \
#     --config fidelity=long_bond 'profiles={"long_bond": {"replicates": 4}}'
# protocols.{txt,csv}, the copy, cpu_use.csv and default_bed_regime's page with long_bond beside it:
#   .runs/keep-s29.sh (as at stop 21)
