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

# ---- .runs/keep-s21.sh
# copy the kept JSON of stop 18's fresh `all` (default, fixed 5 revolutions: revolutions_cap 0, jobs as threads)
set -e
SRC=/work/main/.runs/s21/results
DST=/work/main/docs/results/threads_fixed_length
mkdir -p $DST
for c in $SRC/*/; do
  c=$(basename $c); [ "$c" = sims ] || [ "$c" = accuracy ] || [ "$c" = benchmarks ] || [ "$c" = logs ] && continue
  mkdir -p $DST/$c; cp $SRC/$c/*.json $DST/$c/ 2>/dev/null || true
done
for r in $SRC/sims/default/lammps/*/; do
  r=$(basename $r); [ -f $SRC/sims/default/lammps/$r/run.json ] || continue
  mkdir -p $DST/sims/default/lammps/$r
  cp $SRC/sims/default/lammps/$r/is.json $SRC/sims/default/lammps/$r/run.json $SRC/sims/default/lammps/$r/scene.json $DST/sims/default/lammps/$r/
done
cp $SRC/summary.csv $DST/
if [ -d $SRC/figures ]; then mkdir -p $DST/figures; cp $SRC/figures/*.png $DST/figures/; fi

# ---- then
cp .runs/s21-estimate_before.txt docs/results/threads_fixed_length/estimate_before.txt
(cd benchmarks && ../.venv/bin/python makespan.py --sims ../docs/results/threads_fixed_length/sims/default/lammps --name threads_fixed_length --dag-wall-s 3198)
# then: the case folders, report.html, figures and the runs' is.json removed (identical to two_pass_kernel's: same_as_two_pass_kernel.txt)
