#!/bin/bash
# stop 19: the four runs of stop 18's fresh `all` (docs/results/threads_fixed_length, code of
# 9bbd4e9; their raw folders were in the worktree .runs/s21), one more revolution each at 400
# frames per revolution, while the cohesion study ran on both cores (nice 19; ~2 core-min)
R=.runs/s21/results/sims/default/lammps
PYTHONPATH=$PWD nice -n 19 .venv/bin/python docs/results/regime_check/regime_check.py $R/4c $R/4i $R/3b $R/5b
