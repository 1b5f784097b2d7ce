#!/bin/bash
# How docs/results/kernel3 was made (stop 18), from /work/main.
# ---- worktree: git worktree add .runs/s22 6ddfb48 (pair-loop generation 3), .venv linked

# ---- .runs/s22-run.sh
# stop 18: kernel 3 (6ddfb48) on the cheap families of the default scene at fixed 5 revolutions (revolutions_cap 0),
# to compare drum-level with kernel 2's runs (docs/results/two_pass_kernel, identical to threads_fixed_length)
cd /work/main/.runs/s22
export PYTHONPATH=/work/main/.runs/s22
.venv/bin/python -m granmix.engines.lammps.plugin --force
.venv/bin/python -m granmix unlock
date -u +%FT%TZ > ../s22-start.txt
T=""
for s in 4c 4f 4i 4l 5a 5b 7d 3a 3b; do T="$T results/sims/default/lammps/$s/is.json results/sims/default/lammps/$s+r2/is.json"; done
.venv/bin/snakemake -j2 --config 'profiles={"default": {"revolutions_cap": 0}}' -- $T
echo "rc=$?" ; date -u +%FT%TZ > ../s22-end.txt

# ---- .runs/s22-estimate_before.txt (written a minute after the start, before any run finished): see its header

# ---- the copy and the comparison
DST=docs/results/kernel3; mkdir -p $DST
for r in .runs/s22/results/sims/default/lammps/*/; do n=$(basename $r); [ -f $r/run.json ] || continue; mkdir -p $DST/sims/default/lammps/$n; cp $r/is.json $r/run.json $r/scene.json $DST/sims/default/lammps/$n/; done
cp .runs/s22-estimate_before.txt $DST/estimate_before.txt
.venv/bin/python -m granmix equivalence --reference docs/results/two_pass_kernel/sims/default/lammps --candidate docs/results/kernel3/sims/default/lammps --sims 3a 3b 4c 4f 4i 4l 5a 5b 7d --labels "kernel 2 (stop 16, = stop 18's threads_fixed_length)" "kernel 3" --csv $DST/equivalence.csv --md $DST/equivalence.md
