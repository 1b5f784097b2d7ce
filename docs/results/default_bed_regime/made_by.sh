#!/bin/bash
# stop 20: the default protocol's `all` (full cohesion, K = 2, 5 revolutions lengthened by 2.5 up to
# 15 until the plateau), continued in worktree .runs/s21 at its own commit 9bbd4e9 from stop 18's
# fixed-5-revolution runs (docs/results/threads_fixed_length: contact kernel generation 2), then
# measured and judged again by this stop's code (the bed regime) without simulating:
cd .runs/s21 && PYTHONPATH=$PWD .venv/bin/snakemake -j2 all            # 11:53-12:51 (.runs/s27-run.sh, part 2;
                                                                      #  the CI ran beside it 12:27-12:38)
cd /work/main
.venv/bin/python -m granmix remeasure --fidelity default --results .runs/s21/results        # at 2dfecf5
.venv/bin/python -m granmix protocols --results .runs/s21/results --csv .runs/s21/results/protocols.csv \
  > .runs/s21/results/protocols.txt
.venv/bin/python -m granmix report --results .runs/s21/results --beside .runs/s24/results=long_bond
.runs/keep-s27.sh /work/main/.runs/s21/results docs/results/default_bed_regime   # figures/ dropped: inlined in report.html
# every run's IS_cells series is identical to stop 17's lengthened tree (docs/results/lengthened, same lineage, 26 of 26)
