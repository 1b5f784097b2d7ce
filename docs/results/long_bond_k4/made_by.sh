#!/bin/bash
# stop 19: 4c/4i and 5a/5b under profile long_bond with 4 packing seeds, in the worktree .runs/s24 at
# 3cd878d (long_bond's cap was 20 there; raised to 28 on the command line, as config.yaml now says)
cd .runs/s24 && PYTHONPATH=$PWD .venv/bin/snakemake -j2 results/4i/check.json results/5b/check.json \
  --config fidelity=long_bond 'profiles={"long_bond": {"replicates": 4, "revolutions_cap": 28.0}}'
# first launched with the cap at 20 (09:30), stopped at 10:03 when 4c seed 3 had reached 20 without a
# plateau, relaunched with 28 (runs in progress resumed from their checkpoints); the copy here:
# results/{4c,4i,5a,5b}/*.json and every finished run's is/run/scene.json
# 3a/3b (10:24-10:39), the same invocation with the target results/3b/check.json
