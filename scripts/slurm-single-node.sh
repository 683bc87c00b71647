#!/usr/bin/env bash
# A private single-node Slurm cluster on this machine (munge, slurmctld and slurmd from Debian's
# slurm-wlm), for trying and testing `equivbench submit --slurm` without a cluster (docs/cluster.md).
#   scripts/slurm-single-node.sh start [DIR]   # then: export SLURM_CONF=DIR/slurm.conf
#   scripts/slurm-single-node.sh stop [DIR]
# Everything is private to DIR (default /tmp/equivbench-slurm): its own munge key and socket, its own
# ports (6917/6918), state and logs; it stops only the daemons it started. Needs root (slurmd does),
# and installs slurm-wlm and munge when they are missing.
set -euo pipefail
dir=${2:-/tmp/equivbench-slurm}
conf=$dir/slurm.conf
host=$(hostname -s)

stop() {
  for daemon in slurmd slurmctld munged; do
    if [ -f "$dir/$daemon.pid" ]; then
      pid=$(cat "$dir/$daemon.pid")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 1 40); do kill -0 "$pid" 2>/dev/null || break; sleep 0.25; done
      rm -f "$dir/$daemon.pid"
    fi
  done
}

case "${1:-start}" in
  stop) stop; exit 0 ;;
  start) ;;
  *) echo "usage: $0 start|stop [DIR]" >&2; exit 2 ;;
esac

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge
fi
stop
mkdir -p "$dir/state" "$dir/spool"
chmod 755 "$dir"
[ -s "$dir/munge.key" ] || mungekey --create --keyfile="$dir/munge.key"
chmod 600 "$dir/munge.key"
# foreground daemons in the background: their pids are ours to stop
munged -F --force --socket="$dir/munge.socket" --key-file="$dir/munge.key" --pid-file="$dir/munged.pidfile" \
  --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" > "$dir/munged.out" 2>&1 &
echo $! > "$dir/munged.pid"

cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
cat > "$conf" <<CONF
ClusterName=equivbench
SlurmctldHost=$host
SlurmctldPort=6917
SlurmdPort=6918
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pidfile
SlurmdPidFile=$dir/slurmd.pidfile
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=main Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$conf
for _ in $(seq 1 20); do [ -S "$dir/munge.socket" ] && break; sleep 0.25; done
slurmctld -D -f "$conf" > /dev/null 2>&1 &
echo $! > "$dir/slurmctld.pid"
slurmd -D -f "$conf" > /dev/null 2>&1 &
echo $! > "$dir/slurmd.pid"
for _ in $(seq 1 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    echo "single-node Slurm is up ($cpus CPUs); export SLURM_CONF=$conf"
    exit 0
  fi
  sleep 1
done
echo "Slurm did not come up; see $dir/slurmctld.log and $dir/slurmd.log" >&2
stop
exit 1
