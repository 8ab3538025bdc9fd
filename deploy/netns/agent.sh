#!/bin/bash
# Open MPI launch agent for the network-namespace nodes of deploy/netns/nodes.sh, used in place
# of ssh:  mpirun --mca plm_rsh_agent /path/to/agent.sh --hostfile DIR/hostfile ...
#
# Open MPI calls it as ssh would be called: "agent.sh [ssh options] HOST COMMAND WORDS...". HOST
# (an address or a hostname from DIR/hosts, DIR = $ODEATLAS_NETNS_DIR or /tmp/odeatlas-netns)
# names a node; the command (an orted start line) runs in that node's network namespace and in a
# UTS namespace of its own whose hostname is the node's name, so that Open MPI, which tells nodes
# apart by hostname, sees distinct nodes. Like sshd, it joins the words with spaces and hands
# them to a shell.
set -u
dir=${ODEATLAS_NETNS_DIR:-/tmp/odeatlas-netns}
while [[ $# -gt 0 && $1 == -* ]]; do      # ssh-style options Open MPI may add (-x, -o X, ...)
  case $1 in -o | -l | -p | -i | -F) shift 2 ;; *) shift ;; esac
done
[[ $# -ge 2 ]] || { echo "agent.sh: usage: agent.sh HOST COMMAND..." >&2; exit 255; }
host=$1
shift
[[ -r $dir/hosts ]] || { echo "agent.sh: no $dir/hosts (run deploy/netns/nodes.sh up N $dir)" >&2; exit 255; }
read -r _ ns name < <(awk -v h="$host" '$1 == h || $3 == h { print; exit }' "$dir/hosts") || true
[[ -n ${ns:-} ]] || { echo "agent.sh: unknown host '$host' (not in $dir/hosts)" >&2; exit 255; }
# shellcheck disable=SC2016  # expanded by the inner shell
exec ip netns exec "$ns" unshare --uts /bin/bash -c 'hostname "$1" && shift && eval "$*"' agent.sh "$name" "$@"
