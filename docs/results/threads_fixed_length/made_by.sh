#!/bin/bash
# How docs/results/threads_fixed_length was made (stop 18): run from /work/main, in order.

# ---- worktree: git worktree add .runs/s21 9bbd4e9 (stop 17 landed; jobs as threads), .venv linked, plugin built there
# ---- .runs/s21-estimate_before.txt: PYTHONPATH=.runs/s21 .venv/bin/python -m granmix estimate (before the run)

# ---- .runs/s21-run.sh
# fresh default `all` at the stop-16 scene (fixed 5 revolutions: revolutions_cap 0), for #12's makespan target
cd /work/main/.runs/s21
export PYTHONPATH=/work/main/.runs/s21
.venv/bin/python -m granmix unlock
date -u +%FT%TZ > ../s21-start.txt
.venv/bin/snakemake -j2 all --config 'profiles={"default": {"revolutions_cap": 0}}'
echo "rc=$?" ; date -u +%FT%TZ > ../s21-end.txt

# ---- .runs/keep-s21.sh: the keep script of docs/results/lengthened/made_by.sh (.runs/keep-s19.sh) with
#      SRC=/work/main/.runs/s21/results and DST=/work/main/docs/results/threads_fixed_length

# ---- then
cp .runs/s21-estimate_before.txt docs/results/threads_fixed_length/estimate_before.txt
(cd benchmarks && ../.venv/bin/python makespan.py --sims ../docs/results/threads_fixed_length/sims/default/lammps --name threads_fixed_length --dag-wall-s 3198)
# then: the case folders, report.html, figures and the runs' is.json removed (identical to two_pass_kernel's: same_as_two_pass_kernel.txt)
