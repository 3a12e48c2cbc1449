#!/usr/bin/env bash
# A real single-node SLURM cluster on localhost, for the scale-out test.
#   cluster.sh install   Debian's slurmctld, slurmd, slurm-client, munge (needs root and apt)
#   cluster.sh start     writes a minimal slurm.conf, starts munged, slurmctld and slurmd
#   cluster.sh stop      stops the daemons this script started
set -euo pipefail
STATE=${SLURM_TEST_STATE:-/tmp/forcespace-slurm}
CONF=/etc/slurm/slurm.conf

install() {
  command -v slurmctld >/dev/null && command -v slurmd >/dev/null && command -v munged >/dev/null && return 0
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq slurmctld slurmd slurm-client munge >/dev/null
}

start() {
  mkdir -p "$STATE"/{spool,slurmd,log} /etc/slurm /run/munge /var/log/munge /var/lib/munge /etc/munge
  [ -s /etc/munge/munge.key ] || dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  chown -R munge:munge /etc/munge /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
  chmod 0400 /etc/munge/munge.key
  # a live munged answers on its socket (pgrep would also match a zombie)
  if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged --force || /usr/sbin/munged --force
    touch "$STATE/munged.started"  # ours to stop
    for _ in $(seq 1 20); do
      munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break
      sleep 0.5
    done
  fi
  # every core, whatever OMP_THREAD_LIMIT the tests set (plain nproc honours it)
  cpus=$(nproc --all)
  mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
  cat > "$CONF" <<CONFIG
ClusterName=forcespace
SlurmctldHost=localhost
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# finished jobs stay listed for an hour, longer than any test that reads them (default 300 s)
MinJobAge=3600
ReturnToService=2
StateSaveLocation=$STATE/spool
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
NodeName=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONFIG
  # a clean start: no job of an earlier, killed test session is recovered (it would hold the node)
  rm -rf "${STATE:?}"/spool/* "${STATE:?}"/slurmd/*
  slurmctld -c -f "$CONF"
  slurmd -c -N localhost -f "$CONF"
  for _ in $(seq 1 30); do
    if scontrol ping 2>/dev/null | grep -q UP && sinfo -h -o %T 2>/dev/null | grep -qE "idle|mix"; then
      echo "slurm: up"; return 0
    fi
    sleep 1
  done
  echo "slurm: did not come up" >&2; tail -n 20 "$STATE"/log/*.log >&2; return 1
}

stop() {
  for pid in "$STATE"/slurmd.pid "$STATE"/slurmctld.pid; do
    [ -f "$pid" ] && kill "$(cat "$pid")" 2>/dev/null || true
  done
  pkill -x slurmd 2>/dev/null || true
  pkill -x slurmctld 2>/dev/null || true
  for _ in $(seq 1 10); do
    { pgrep -x slurmd || pgrep -x slurmctld; } >/dev/null || break
    sleep 0.5
  done
  for daemon in slurmd slurmctld slurmstepd; do pkill -9 -x "$daemon" 2>/dev/null || true; done
  if [ -f "$STATE/munged.started" ]; then
    pkill -x munged 2>/dev/null || true
    rm -f "$STATE/munged.started"
  fi
}

"$@"
