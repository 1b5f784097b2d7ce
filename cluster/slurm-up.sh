#!/usr/bin/env bash
# A one-node SLURM cluster on this machine (Debian's slurm-wlm 22.05): munge, MariaDB for the
# accounting that `sacct` (and Snakemake's SLURM executor) reads, slurmdbd, slurmctld, slurmd.
# Idempotent: a running cluster is left as it is. Needs root. Prints one line saying why when
# it cannot start (tests then skip). `cluster/slurm-down.sh` stops it.
set -euo pipefail
say() { echo "slurm-up: $*"; }
[ "$(id -u)" = 0 ] || { say "needs root"; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v slurmdbd >/dev/null || ! command -v mariadbd >/dev/null; then
  command -v apt-get >/dev/null || { say "slurm-wlm, slurmdbd and mariadb-server are not installed and there is no apt-get"; exit 1; }
  say "installing Debian's slurm-wlm, slurmdbd, munge and mariadb-server (apt-get, a few minutes)"
  (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
     slurm-wlm slurmdbd slurm-client munge mariadb-server) >/dev/null || { say "apt-get install failed"; exit 1; }
fi
if sinfo -h -o %T 2>/dev/null | grep -qE "idle|mix|alloc"; then
  sacctmgr -n show assoc where user=root account=granmix format=account%30 | grep -qw granmix \
    || sacctmgr -i add user root Account=granmix >/dev/null
  say "running"; exit 0
fi

CPUS=$(nproc); MEM=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
HOST=$(hostname -s)
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge /var/run/mysqld
# munge: a key, then the daemon
[ -s /etc/munge/munge.key ] || { mkdir -p /etc/munge; dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none; }
chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge 2>/dev/null || true
chmod 400 /etc/munge/munge.key
pgrep -x munged >/dev/null || su -s /bin/sh munge -c "/usr/sbin/munged" || /usr/sbin/munged --force
# MariaDB: the accounting database
chown mysql:mysql /var/run/mysqld
if ! pgrep -x mariadbd >/dev/null; then
  (/usr/sbin/mariadbd --user=mysql --skip-networking=0 --bind-address=127.0.0.1 >/var/log/slurm/mariadb.log 2>&1 &)
  for _ in $(seq 60); do mysqladmin ping >/dev/null 2>&1 && break; sleep 0.5; done
fi
mysql -e "CREATE DATABASE IF NOT EXISTS slurm_acct_db; CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'granmix'; GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"
cat > /etc/slurm/slurmdbd.conf <<CONF
AuthType=auth/munge
DbdHost=localhost
SlurmUser=root
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=granmix
StorageLoc=slurm_acct_db
LogFile=/var/log/slurm/slurmdbd.log
PidFile=/run/slurmdbd.pid
CONF
chmod 600 /etc/slurm/slurmdbd.conf
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=granmix
SlurmctldHost=$HOST
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/linux
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
MpiDefault=none
ReturnToService=2
MinJobAge=3600
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=main Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
pgrep -x slurmdbd >/dev/null || /usr/sbin/slurmdbd
for _ in $(seq 60); do sacctmgr -n list cluster >/dev/null 2>&1 && break; sleep 0.5; done
sacctmgr -n list cluster format=cluster%30 | grep -qw granmix || sacctmgr -i add cluster granmix >/dev/null
sacctmgr -n list account format=account%30 | grep -qw granmix || sacctmgr -i add account granmix Description=granmix Organization=granmix >/dev/null
# root (who runs the jobs here) needs an association with the account the profile names
sacctmgr -n show assoc where user=root account=granmix format=account%30 | grep -qw granmix \
  || sacctmgr -i add user root Account=granmix >/dev/null
pgrep -x slurmctld >/dev/null || /usr/sbin/slurmctld
pgrep -x slurmd >/dev/null || /usr/sbin/slurmd
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -qE "idle|mix|alloc" && break; sleep 0.5; done
sinfo -h -o %T | grep -qE "idle|mix|alloc" || { say "the node did not come up: $(sinfo -h -o '%T %E' 2>&1 | head -1)"; exit 1; }
say "running: cluster granmix, node $HOST, $CPUS CPUs, partition main, account granmix"
