#!/bin/bash
# How docs/results/kernel4 was made (stop 22), from /work/main.
# ---- worktree: git worktree add .runs/s31 803d3fd (pair-loop generation 4), .venv linked

# ---- .runs/s31-run.sh (run with JOBS=1 beside the last long_bond runs, then restarted with JOBS=2
#      once they ended: 5a's first call was killed, so its run.json has no cpu_fraction)
# generation 4 on the cheap families of the default scene at fixed 5 revolutions (revolutions_cap 0),
# the drum-level comparison with generation 3's runs (docs/results/kernel3, 6ddfb48)
cd /work/main/.runs/s31
export PYTHONPATH=/work/main/.runs/s31
.venv/bin/python -m granmix.engines.lammps.plugin --force
.venv/bin/python -m granmix unlock
T=""
for s in 4c 4f 4i 4l 5a 5b 7d 3a 3b; do T="$T results/sims/default/lammps/$s/is.json results/sims/default/lammps/$s+r2/is.json"; done
.venv/bin/snakemake -j${JOBS:-2} --config 'profiles={"default": {"revolutions_cap": 0}}' -- $T

# ---- estimate_before.txt: `python -m granmix estimate --fidelity default --configfile cap0.yaml`
#      (cap0.yaml: profiles: {default: {revolutions_cap: 0}}), written before the runs started

# ---- the copy and the comparison (.runs/keep-s31.sh)
DST=docs/results/kernel4; mkdir -p $DST
for r in .runs/s31/results/sims/default/lammps/*/; do n=$(basename $r); [ -f $r/run.json ] || continue; mkdir -p $DST/sims/default/lammps/$n; cp $r/is.json $r/run.json $r/scene.json $DST/sims/default/lammps/$n/; done
cp .runs/s31-estimate_before.txt $DST/estimate_before.txt
.venv/bin/python -m granmix equivalence --reference docs/results/kernel3/sims/default/lammps --candidate $DST/sims/default/lammps --sims 3a 3b 4c 4f 4i 4l 5a 5b 7d --labels "kernel 3 (stop 18)" "kernel 4" --csv $DST/equivalence.csv --md $DST/equivalence.md
