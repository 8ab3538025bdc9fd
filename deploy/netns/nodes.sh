#!/bin/bash
# Several "nodes" on one Linux machine: one network namespace per node, joined by a bridge in
# the root namespace, each with its own IPv4 address; all share the filesystem. Open MPI reaches
# them over TCP through deploy/netns/agent.sh (see docs/deploy-netns.md).
#
#   nodes.sh up N [DIR]     create N nodes; write DIR/hosts, DIR/hostfile, DIR/state
#   nodes.sh down [DIR]     kill what still runs in them, remove exactly what `up` created
#   nodes.sh status [DIR]   list the nodes and the processes in each
#   nodes.sh pids I [DIR]   pids of the processes in node I's network namespace
#
# DIR defaults to $ODEATLAS_NETNS_DIR or /tmp/odeatlas-netns. Environment for `up`:
#   NETNS_PREFIX  names: bridge PREFIXbr, host-side veths PREFIXvI, namespaces PREFIX-nodeI
#                 (1-8 of [a-z0-9], default "oanet")
#   NETNS_SUBNET  first three octets of the /24 (default 10.213.0): node I is .I, the bridge .254
#   NETNS_SLOTS   slots per node in DIR/hostfile (default 2)
# Needs root (CAP_NET_ADMIN, CAP_SYS_ADMIN) and iproute2.
set -euo pipefail

die() { echo "nodes.sh: $*" >&2; exit 1; }

cmd=${1:-}
case $cmd in
  up) n=${2:-}; dir=${3:-${ODEATLAS_NETNS_DIR:-/tmp/odeatlas-netns}} ;;
  pids) node=${2:-}; dir=${3:-${ODEATLAS_NETNS_DIR:-/tmp/odeatlas-netns}} ;;
  down|status) dir=${2:-${ODEATLAS_NETNS_DIR:-/tmp/odeatlas-netns}} ;;
  *) sed -n '2,19s/^# \{0,1\}//p' "$0" >&2; exit 2 ;;
esac
state=$dir/state

# Record one created object: "netns NAME", "link NAME", "dir PATH", "netnsdir" (the /run/netns
# mount point, made by the first `ip netns add` on a machine) or "file PATH".
record() { echo "$*" >>"$state"; }

down() {
  [[ -f $state ]] || { echo "nodes.sh: nothing to take down in $dir (no state file)"; return 0; }
  local -a lines=()
  mapfile -t lines <"$state"
  local i kind name rc=0
  # First stop every process still in our namespaces (they were started there by us).
  for ((i = ${#lines[@]} - 1; i >= 0; i--)); do
    read -r kind name <<<"${lines[i]}"
    if [[ $kind == netns ]] && ip netns list | awk '{print $1}' | grep -qx -- "$name"; then
      local pids tries=0
      while pids=$(ip netns pids "$name" 2>/dev/null) && [[ -n $pids ]]; do
        # shellcheck disable=SC2086
        kill -9 $pids 2>/dev/null || true
        ((++tries > 50)) && { echo "nodes.sh: processes survive in $name: $pids" >&2; rc=1; break; }
        sleep 0.1
      done
    fi
  done
  for ((i = ${#lines[@]} - 1; i >= 0; i--)); do
    read -r kind name <<<"${lines[i]}"
    case $kind in
      netns) if ip netns list | awk '{print $1}' | grep -qx -- "$name"; then ip netns del "$name" || rc=1; fi ;;
      link) if ip link show dev "$name" >/dev/null 2>&1; then ip link del dev "$name" || rc=1; fi ;;
      netnsdir) if [[ -d /run/netns ]] && [[ -z $(ls -A /run/netns) ]]; then
                  umount /run/netns 2>/dev/null || true
                  rmdir /run/netns 2>/dev/null || true
                fi ;;
      file) rm -f -- "$name" ;;
      dir) : ;;  # removed last, below
    esac
  done
  rm -f -- "$state"
  for ((i = ${#lines[@]} - 1; i >= 0; i--)); do
    read -r kind name <<<"${lines[i]}"
    [[ $kind == dir ]] && { rmdir -- "$name" 2>/dev/null || echo "nodes.sh: left $name (not empty)" >&2; }
  done
  return $rc
}

up() {
  [[ $n =~ ^[1-9][0-9]?$ && $n -le 50 ]] || die "up: N must be 1..50, not '$n'"
  local prefix=${NETNS_PREFIX:-oanet} subnet=${NETNS_SUBNET:-10.213.0} slots=${NETNS_SLOTS:-2}
  [[ $prefix =~ ^[a-z0-9]{1,8}$ ]] || die "NETNS_PREFIX must be 1-8 of [a-z0-9], not '$prefix'"
  [[ $subnet =~ ^[0-9]{1,3}\.[0-9]{1,3}\.[0-9]{1,3}$ ]] || die "NETNS_SUBNET must be like 10.213.0, not '$subnet'"
  [[ $slots =~ ^[1-9][0-9]*$ ]] || die "NETNS_SLOTS must be a positive integer"
  [[ -e $state ]] && die "$state exists: run 'nodes.sh down $dir' first"
  # Refuse to reuse anything that exists already.
  ip link show dev "${prefix}br" >/dev/null 2>&1 && die "link ${prefix}br exists already"
  for ((i = 1; i <= n; i++)); do
    ip netns list | awk '{print $1}' | grep -qx -- "$prefix-node$i" && die "namespace $prefix-node$i exists already"
    ip link show dev "${prefix}v$i" >/dev/null 2>&1 && die "link ${prefix}v$i exists already"
  done
  if ip -4 -o addr show | awk '{print $4}' | grep -q "^${subnet//./\\.}\."; then
    die "subnet $subnet.0/24 is in use on this machine (choose NETNS_SUBNET)"
  fi
  if [[ ! -d $dir ]]; then mkdir -p -- "$dir"; : >"$state"; record dir "$dir"; else : >"$state"; fi
  trap 'echo "nodes.sh: up failed; undoing" >&2; down || true' ERR
  [[ -d /run/netns ]] || record netnsdir

  ip link add "${prefix}br" type bridge
  record link "${prefix}br"
  ip addr add "$subnet.254/24" dev "${prefix}br"
  ip link set "${prefix}br" up
  : >"$dir/hosts"; record file "$dir/hosts"
  : >"$dir/hostfile"; record file "$dir/hostfile"
  for ((i = 1; i <= n; i++)); do
    local ns=$prefix-node$i
    ip netns add "$ns"
    record netns "$ns"
    ip link add "${prefix}v$i" type veth peer name eth0 netns "$ns"
    record link "${prefix}v$i"
    ip link set "${prefix}v$i" master "${prefix}br"
    ip link set "${prefix}v$i" up
    ip -n "$ns" link set lo up
    ip -n "$ns" addr add "$subnet.$i/24" dev eth0
    ip -n "$ns" link set eth0 up
    echo "$subnet.$i $ns $prefix-node$i" >>"$dir/hosts"     # address, namespace, hostname
    echo "$subnet.$i slots=$slots" >>"$dir/hostfile"
  done
  trap - ERR
  echo "nodes.sh: $n node(s) up in $subnet.0/24 (head: $subnet.254 on ${prefix}br); hosts: $dir/hosts"
  echo "  mpirun --hostfile $dir/hostfile --mca plm_rsh_agent $(cd "$(dirname "$0")" && pwd)/agent.sh \\"
  echo "         --mca btl tcp,self --mca btl_tcp_if_include $subnet.0/24 --mca oob_tcp_if_include $subnet.0/24 ..."
  echo "  (with ODEATLAS_NETNS_DIR=$dir in the environment unless it is the default)"
}

case $cmd in
  up) up ;;
  down) down ;;
  status)
    [[ -f $dir/hosts ]] || { echo "no nodes in $dir"; exit 0; }
    while read -r ip ns name; do
      echo "$name  $ip  netns $ns  pids: $(ip netns pids "$ns" 2>/dev/null | tr '\n' ' ')"
    done <"$dir/hosts" ;;
  pids)
    [[ -f $dir/hosts ]] || die "no nodes in $dir"
    ns=$(awk -v i="$node" 'NR == i {print $2}' "$dir/hosts")
    [[ -n $ns ]] || die "no node $node in $dir/hosts"
    ip netns pids "$ns" ;;
esac
