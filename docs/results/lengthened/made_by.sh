#!/bin/bash
# How docs/results/lengthened was made (stop 17): the three scripts run from /work/main, in order.

# ---- .runs/s19-seed.sh
# stop 17: seed the capped default `all` (worktree .runs/s19) with stop 16's finished 5-revolution runs
# (.runs/s17, same lineage): only their run state is kept (progress.json, frames.done.gz,
# final.restart, engine logs); prepare and simulate outputs are removed so that Snakemake reruns
# both: prepare keeps the finished run, simulate restores it and lengthens it toward its plateau.
set -e
SRC=/work/main/.runs/s17/results/sims/default/lammps
DST=/work/main/.runs/s19/results/sims/default/lammps
mkdir -p $DST
cp -a $SRC/. $DST/
for d in $DST/*/; do
  rm -f $d/scene.json $d/data.init $d/dump.txt.gz $d/run.json $d/is.json
done
ls $DST | wc -l

# ---- .runs/s19-run.sh
# stop 17: the default `all` with runs lengthened toward their plateau (revolutions_cap 15, step 2.5),
# seeded with stop 16's finished 5-revolution runs (.runs/s19-seed.sh); resumable: rerun this script
cd /work/main/.runs/s19
export PYTHONPATH=/work/main/.runs/s19 PATH=/work/main/.venv/bin:$PATH
echo "start $(date +%s) $(date)"
/work/main/.venv/bin/python -m snakemake -j2 all
echo "all end $? $(date +%s) $(date)"

# ---- .runs/keep-s19.sh
# copy the kept JSON of stop 17's `all` (default, runs lengthened toward their plateau) into docs/results/lengthened
set -e
SRC=/work/main/.runs/s19/results
DST=/work/main/docs/results/lengthened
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
cp $SRC/summary.csv $SRC/report.html $DST/
if [ -d $SRC/figures ]; then mkdir -p $DST/figures; cp $SRC/figures/*.png $DST/figures/; fi
