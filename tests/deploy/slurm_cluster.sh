#!/bin/bash
# A real one-node SLURM cluster on this machine for the deployment tests: munged, slurmctld and
# slurmd on 127.0.0.1, a node with SLURM_CI_CPUS CPUs (default 4: more than the cores, so that
# several ranks fit), the CPU backend. Follows shared/reference/slurm-single-node.md (its
# settings: MpiDefault=pmix, cred_expire=10 for a quick requeue, a scheduler without pauses).
#   slurm_cluster.sh up | down | wait JOBID [TIMEOUT_S]
# `up` needs Debian's slurm-wlm, slurmctld, slurmd, slurm-client and munge (deploy/setup.sh test
# installs them); `down` stops exactly the daemons `up` started, by PID, and removes its files.
set -euo pipefail
dir=${SLURM_CI_DIR:-/tmp/odeatlas-slurm}
conf=/etc/slurm/slurm.conf
mark="# written by odeatlas tests/deploy/slurm_cluster.sh"
say() { echo "[slurm_cluster] $*" >&2; }

running() {  # running PIDFILE COMM
  local pid; pid=$(cat "$1" 2>/dev/null) || return 1
  [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$2" ] && [ "$(awk '{print $3}' "/proc/$pid/stat")" != Z ]
}

stop() {  # stop PIDFILE COMM
  running "$1" "$2" || { rm -f "$1"; return 0; }
  local pid; pid=$(cat "$1")
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 50); do running "$1" "$2" || break; sleep 0.1; done
  if running "$1" "$2"; then kill -KILL "$pid" 2>/dev/null || true; fi
  rm -f "$1"
}

up() {
  for p in slurmctld slurmd sbatch munged; do
    command -v "$p" >/dev/null || [ -x "/usr/sbin/$p" ] || { echo "SKIP: $p not installed (apt-get install slurm-wlm munge)"; exit 77; }
  done
  if [ -e "$conf" ] && ! grep -qF "$mark" "$conf"; then echo "SKIP: $conf belongs to someone else"; exit 77; fi
  mkdir -p "$dir"/{ctld,spool,run,log} /etc/slurm
  if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    [ -s /etc/munge/munge.key ] || mungekey --create --keyfile=/etc/munge/munge.key
    chown munge:munge /etc/munge/munge.key && chmod 0400 /etc/munge/munge.key
    install -d -o munge -g munge -m 0755 /run/munge
    runuser -u munge -- /usr/sbin/munged --force
    touch "$dir/run/munged.ours"
    for _ in $(seq 50); do munge -n 2>/dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
  fi
  local node cpus mem
  node=$(hostname -s)
  cpus=${SLURM_CI_CPUS:-4}
  mem=$(( $(free -m | awk '/^Mem:/{print $2}') - 1024 ))
  cat > "$conf" <<CONF
$mark
ClusterName=odeatlas-ci
SlurmctldHost=$node(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=cred_expire=10
MpiDefault=pmix
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_interval=5,bf_interval=5
SlurmdParameters=config_overrides
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MailProg=/bin/true
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
ReturnToService=2
MinJobAge=300
KillWait=10
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus Sockets=1 CoresPerSocket=$cpus ThreadsPerCore=1 RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$node Default=YES MaxTime=INFINITE State=UP
CONF
  running "$dir/run/slurmctld.pid" slurmctld || slurmctld -c
  running "$dir/run/slurmd.pid" slurmd || slurmd
  for _ in $(seq 150); do
    case $(sinfo -h -N -n "$node" -o %T 2>/dev/null || true) in idle*|mixed*|alloc*) say "up: node $node, $cpus CPUs"; return 0 ;; esac
    sleep 0.2
  done
  say "the node did not become idle"; sinfo -N >&2 || true; exit 1
}

down() {
  scancel --full -u root 2>/dev/null || true
  for _ in $(seq 100); do [ -z "$(squeue -h 2>/dev/null)" ] && break; sleep 0.1; done
  stop "$dir/run/slurmd.pid" slurmd
  stop "$dir/run/slurmctld.pid" slurmctld
  for pid in $(pgrep -x slurmstepd || true); do kill -KILL "$pid" 2>/dev/null || true; done
  if [ -e "$dir/run/munged.ours" ]; then stop /run/munge/munged.pid munged; fi
  if grep -qF "$mark" "$conf" 2>/dev/null; then rm -f "$conf"; fi
  rm -rf "$dir"
}

wait_job() {  # wait JOBID [TIMEOUT]: until it has left the queue; prints its final state
  local id=$1 limit=${2:-300} t=0 state=
  while [ "$t" -lt $((limit * 4)) ]; do
    state=$(scontrol show job "$id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 || true)
    case $state in COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE) echo "$state"; return 0 ;; esac
    sleep 0.25; t=$((t + 1))
  done
  echo "TIMEOUT_WAITING($state)"; return 1
}

case ${1:-} in
  up) up ;;
  down) down ;;
  wait) wait_job "${2:?JOBID}" "${3:-300}" ;;
  *) echo "usage: slurm_cluster.sh up | down | wait JOBID [TIMEOUT_S]" >&2; exit 2 ;;
esac
