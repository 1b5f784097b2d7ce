#!/usr/bin/env bash
# Stop the one-node SLURM cluster of cluster/slurm-up.sh (its daemons; the database stays).
for d in slurmd slurmctld slurmdbd mariadbd munged; do pkill -x "$d" 2>/dev/null || true; done
for _ in $(seq 40); do
  alive=0; for d in slurmd slurmctld slurmdbd mariadbd munged; do pgrep -x "$d" >/dev/null && alive=1; done
  [ "$alive" = 0 ] && break; sleep 0.25
done
echo "slurm-down: stopped"
