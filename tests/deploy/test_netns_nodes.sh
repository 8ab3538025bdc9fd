#!/bin/bash
# Several nodes on one machine: network namespaces (deploy/netns/nodes.sh) joined by a bridge, Open
# MPI over TCP between them (launched through deploy/netns/agent.sh). One scan spreads over all
# nodes with node-local rank numbering; then every odeatlas process of one node is killed with
# SIGKILL mid-scan, the scan resumes on the remaining nodes only, and the atlas must equal, dataset
# by dataset and bit for bit, an uninterrupted single-process run of the same job.
#
# Usage: test_netns_nodes.sh ODEATLAS [MPIRUN]
# Environment: NETNS_TEST_NODES (2 or 3, default 3), NETNS_TEST_RANKS_PER_NODE (default 2),
#              NETNS_TEST_KILL (the node to kill, 1..NODES, default 1: the one holding rank 0),
#              NETNS_TEST_KEEP=1 keeps the temp dir (logs) on failure.
# Prints "netns multi-node: ok" and exits 0; exits 1 with "FAIL: reason"; prints "SKIP: ..." and
# exits 77 where network namespaces cannot be made (no root / CAP_NET_ADMIN / CAP_SYS_ADMIN).
set -uo pipefail

SRC_BIN=${1:-}
MPIRUN=${2:-mpirun}
HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
NODES_SH=$ROOT/deploy/netns/nodes.sh
AGENT=$ROOT/deploy/netns/agent.sh
PY=/usr/bin/python3
NODES=${NETNS_TEST_NODES:-3}
RPN=${NETNS_TEST_RANKS_PER_NODE:-2}
KILL=${NETNS_TEST_KILL:-1}
T0=$SECONDS

say() { echo "[netns-test $((SECONDS - T0))s] $*"; }
skip() { echo "SKIP: $*"; exit 77; }

[[ -n $SRC_BIN && -x $SRC_BIN ]] || { echo "FAIL: usage: $0 ODEATLAS [MPIRUN] (no executable '$SRC_BIN')"; exit 1; }
command -v "$MPIRUN" >/dev/null || { echo "FAIL: no mpirun '$MPIRUN'"; exit 1; }
[[ $NODES =~ ^[23]$ ]] || { echo "FAIL: NETNS_TEST_NODES must be 2 or 3"; exit 1; }
[[ $RPN =~ ^[1-4]$ ]] || { echo "FAIL: NETNS_TEST_RANKS_PER_NODE must be 1..4"; exit 1; }
[[ $KILL =~ ^[0-9]+$ && $KILL -ge 1 && $KILL -le $NODES ]] || { echo "FAIL: NETNS_TEST_KILL must be 1..$NODES"; exit 1; }

# Can this machine make network namespaces? Root with CAP_NET_ADMIN (bit 12) and CAP_SYS_ADMIN (21).
[[ $EUID -eq 0 ]] || skip "not root: network namespaces need CAP_NET_ADMIN"
capeff=$((16#$(awk '/^CapEff:/ {print $2}' /proc/self/status)))
(((capeff >> 12) & 1)) || skip "no CAP_NET_ADMIN"
(((capeff >> 21) & 1)) || skip "no CAP_SYS_ADMIN (needed for namespaces)"
for tool in ip unshare awk; do command -v $tool >/dev/null || skip "no '$tool' (iproute2/util-linux)"; done
unshare --net --uts true 2>/dev/null || skip "cannot create network/UTS namespaces here"
if ! [[ -x $PY ]] || ! "$PY" -c "import h5py, numpy" 2>/dev/null; then echo "FAIL: $PY lacks h5py/numpy"; exit 1; fi

TMP=$(mktemp -d /tmp/odeatlas-netns-test.XXXXXX)
NDIR=$TMP/nodes
PREFIX=oat$(($$ % 100000))
MPIRUN_PID=
REF_PID=
CLEANED=

# Stop what we started, take the nodes down (that kills whatever is left in them), remove TMP.
cleanup() {
  [[ -n $CLEANED ]] && return 0
  CLEANED=1
  local p
  for p in $MPIRUN_PID $REF_PID; do
    if kill -0 "$p" 2>/dev/null; then kill -TERM "$p" 2>/dev/null; sleep 1; kill -KILL "$p" 2>/dev/null; fi
    wait "$p" 2>/dev/null
  done
  [[ -f $NDIR/state ]] && "$NODES_SH" down "$NDIR" >/dev/null
  # Anything still running our private binary copy (none expected) goes too, by pid.
  for p in $(our_pids); do kill -9 "$p" 2>/dev/null; done
  if [[ -n ${NETNS_TEST_KEEP:-} && -n ${FAILED:-} ]]; then echo "kept $TMP"; else rm -rf -- "$TMP"; fi
}
FAILED=
fail() { echo "FAIL: $*"; FAILED=1; cleanup; exit 1; }
trap 'FAILED=1; cleanup' EXIT
trap 'echo "FAIL: interrupted"; FAILED=1; cleanup; exit 130' INT TERM

# Pids of processes running our copy of the binary (anywhere on the machine).
our_pids() {
  local e
  for e in /proc/[0-9]*/exe; do
    [[ $(readlink "$e" 2>/dev/null) == "$TMP/bin/odeatlas"* ]] && { e=${e#/proc/}; echo "${e%/exe}"; }
  done
}
# Pids of odeatlas processes (our copy) in node I's network namespace.
node_ranks() {
  local p
  for p in $("$NODES_SH" pids "$1" "$NDIR" 2>/dev/null); do
    [[ $(readlink "/proc/$p/exe" 2>/dev/null) == "$TMP/bin/odeatlas" ]] && echo "$p"
  done
}

# A stable copy of the binary (the build tree may be rebuilt meanwhile).
mkdir -p "$TMP/bin" "$TMP/tmp" "$TMP/run" || fail "cannot make $TMP"
cp "$SRC_BIN" "$TMP/bin/odeatlas" || fail "cannot copy $SRC_BIN"
BIN=$TMP/bin/odeatlas

# The job: tests/scan/long_job.toml enlarged to 48 x 48 problems (144 tiles of 16) with a
# longer transient: about 15 s on two cores.
JOB=$TMP/job.toml
cp "$ROOT/tests/scan/long_job.toml" "$JOB" || fail "cannot copy the job"
SETS=(--set "axes.0.linspace=[0.2, 6.0, 48]" --set "axes.1.linspace=[0.5, 2.0, 48]"
      --set protocol.transient_periods=2000)
TILES=144

# The nodes. Names carry our pid; the subnet is derived from it and moved on if in use.
up_err=
for try in 0 1 2 3 4; do
  SUBNET=10.$((200 + ($$ / 250 + try) % 50)).$(($$ % 250))
  if up_err=$(NETNS_PREFIX=$PREFIX NETNS_SUBNET=$SUBNET NETNS_SLOTS=$RPN "$NODES_SH" up "$NODES" "$NDIR" 2>&1); then
    up_err=
    break
  fi
  [[ $up_err == *"is in use"* ]] || break
done
if [[ -n $up_err ]]; then
  [[ $up_err == *"Operation not permitted"* || $up_err == *"Permission denied"* ]] && skip "cannot create namespaces: $up_err"
  fail "nodes.sh up: $up_err"
fi
say "$NODES nodes up: $(awk '{printf "%s=%s ", $3, $1}' "$NDIR/hosts")"

export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_NUM_THREADS=1
export ODEATLAS_NETNS_DIR=$NDIR
export TMPDIR=$TMP/tmp   # Open MPI's session directories (HNP, orteds) land here
# shellcheck disable=SC2054  # "tcp,self" is one MCA value
MCA=(--mca plm_rsh_agent "$AGENT" --mca plm_rsh_no_tree_spawn 1
     --mca btl tcp,self --mca btl_tcp_if_include "$SUBNET.0/24" --mca oob_tcp_if_include "$SUBNET.0/24"
     --mca mpi_yield_when_idle 1 --bind-to none
     -x ODEATLAS_LOCK_HEARTBEAT_SECONDS=1 -x ODEATLAS_LOCK_STALE_SECONDS=4)  # a dead node's lock: stale after 4 s
mpirun_on() {  # HOSTFILE NP ARGS...
  local hf=$1 np=$2
  shift 2
  "$MPIRUN" --hostfile "$hf" -np "$np" "${MCA[@]}" "$@"
}
NP=$((NODES * RPN))

# 1. Placement: every rank in its node's namespace, with the node's hostname.
# shellcheck disable=SC2016  # expanded by the rank's shell
place=$(timeout 60 "$MPIRUN" --hostfile "$NDIR/hostfile" -np "$NP" "${MCA[@]}" /bin/bash -c \
  'echo "$OMPI_COMM_WORLD_RANK $(hostname) $(ip netns identify $$)"' 2>&1) || fail "placement run failed: $place"
for ((r = 0; r < NP; r++)); do
  want=$(awk -v i=$((r / RPN + 1)) 'NR == i {print $3, $2}' "$NDIR/hosts")
  got=$(awk -v r=$r '$1 == r {print $2, $3}' <<<"$place")
  [[ $got == "$want" ]] || fail "rank $r runs on '$got', expected '$want': $place"
done
say "placement ok: $(sort -n <<<"$place" | awk '{printf "%s@%s ", $1, $2}')"

# 2. The reference: one process, no mpirun, uninterrupted (2 threads: thread counts do not change
#    the bytes).
REF=$TMP/ref.h5
OMP_NUM_THREADS=2 OMPI_MCA_ess_singleton_isolated=1 "$BIN" run "$JOB" --out "$REF" --backend cpu \
  --progress-interval 0 "${SETS[@]}" >"$TMP/ref.log" 2>&1 &
REF_PID=$!
wait $REF_PID || fail "reference run failed: $(tail -5 "$TMP/ref.log")"
REF_PID=
say "reference run done: $(grep -o 'scan complete.*' "$TMP/ref.log")"

# 3. The scan over all nodes; node-local ranks from the ranks' own log lines.
OUT=$TMP/run/atlas.h5
mpirun_on "$NDIR/hostfile" "$NP" "$BIN" --log-level debug run "$JOB" --out "$OUT" --backend cpu \
  --progress-interval 0 "${SETS[@]}" >"$TMP/run1.log" 2>&1 &
MPIRUN_PID=$!
# Wait until about a third of the tiles are done (the run log gets a line per finished tile).
deadline=$((SECONDS + 60))
while :; do
  done_tiles=$({ wc -l <"$OUT.runlog"; } 2>/dev/null || echo 0)
  ((done_tiles >= TILES / 3)) && break
  kill -0 $MPIRUN_PID 2>/dev/null || fail "the multi-node run ended before the kill: $(tail -20 "$TMP/run1.log")"
  ((SECONDS < deadline)) || fail "only $done_tiles tiles after 60 s: $(tail -20 "$TMP/run1.log")"
  sleep 0.1
done
for ((r = 0; r < NP; r++)); do
  grep -q "\[rank $r\] \[debug\] backend cpu on rank $r (local rank $((r % RPN)) of $RPN)" "$TMP/run1.log" ||
    fail "rank $r does not report local rank $((r % RPN)) of $RPN: $(grep 'local rank' "$TMP/run1.log")"
done
say "node-local ranks ok: $(grep -o 'rank [0-9]* (local rank [0-9]* of [0-9]*)' "$TMP/run1.log" | sort -n -k2 | tr '\n' ';')"

# 4. Node KILL dies: SIGKILL to every odeatlas process in its namespace.
victims=$(node_ranks "$KILL" | tr '\n' ' ')
[[ $(wc -w <<<"$victims") -eq $RPN ]] || fail "expected $RPN odeatlas processes on node $KILL, found '$victims'"
# shellcheck disable=SC2086
kill -9 $victims
say "killed node $KILL (pids $victims) at $(wc -l <"$OUT.runlog") of $TILES tiles"
for ((i = 0; i < 300; i++)); do kill -0 $MPIRUN_PID 2>/dev/null || break; sleep 0.1; done
kill -0 $MPIRUN_PID 2>/dev/null && fail "mpirun still runs 30 s after node $KILL died"
wait $MPIRUN_PID
rc=$?
MPIRUN_PID=
((rc != 0)) || fail "mpirun exited 0 although node $KILL was killed"
# Nothing of the job may survive on any node (ranks or orteds).
for ((i = 0; i < 50; i++)); do
  left=$(for ((n = 1; n <= NODES; n++)); do "$NODES_SH" pids $n "$NDIR"; done | tr '\n' ' ')
  [[ -z ${left// /} ]] && break
  sleep 0.1
done
[[ -z ${left// /} ]] || fail "processes left on the nodes after the abort: $left"
status=$("$BIN" status "$OUT" 2>&1) || fail "status of the interrupted atlas failed: $status"
grep -q incomplete <<<"$status" || fail "the atlas is not incomplete after the kill: $status"
say "mpirun exited $rc; atlas incomplete: $(grep -m1 'tiles:' <<<"$status" | sed 's/^ *//')"

# 5. Resume on the surviving nodes only: first refused while the dead node's lock is fresh (its
# host is another, so only its heartbeat can tell), then taken over once it is stale.
early=$(ODEATLAS_LOCK_STALE_SECONDS=4 "$BIN" run "$JOB" --out "$OUT" --backend cpu "${SETS[@]}" 2>&1)
rc=$?
((rc == 2)) && grep -q "is being written by another run (host $(awk -v k="$KILL" 'NR == k {print $3}' "$NDIR/hosts")" <<<"$early" ||
  fail "a resume while the dead node's lock is fresh was not refused (exit $rc): $early"
sleep 5
awk -v k="$KILL" 'NR != k' "$NDIR/hostfile" >"$TMP/hostfile.survivors"
NP2=$(((NODES - 1) * RPN))
mpirun_on "$TMP/hostfile.survivors" "$NP2" "$BIN" --log-level debug run "$JOB" --out "$OUT" --backend cpu \
  --progress-interval 0 "${SETS[@]}" >"$TMP/run2.log" 2>&1 &
MPIRUN_PID=$!
# Where do the resumed ranks run? Sample the namespaces until all ranks are up.
seen=
while kill -0 $MPIRUN_PID 2>/dev/null; do
  counts=
  for ((n = 1; n <= NODES; n++)); do counts+="$(node_ranks $n | wc -l) "; done
  read -ra c <<<"$counts"
  ((c[KILL - 1] == 0)) || fail "a resumed rank runs on the killed node $KILL (ranks per node: $counts)"
  total=0
  for x in "${c[@]}"; do total=$((total + x)); done
  ((total == NP2)) && { seen=$counts; break; }
  sleep 0.05
done
wait $MPIRUN_PID
rc=$?
MPIRUN_PID=
((rc == 0)) || fail "resume on the surviving nodes exited $rc: $(tail -20 "$TMP/run2.log")"
[[ -n $seen ]] || fail "never saw the $NP2 resumed ranks on the surviving nodes"
resumed=$(grep -o 'resuming .*' "$TMP/run2.log") || fail "the second run did not resume: $(tail -5 "$TMP/run2.log")"
grep -q "replaced a stale lock (.*no heartbeat from host" "$TMP/run2.log" || fail "the dead node's lock was not replaced as stale: $(grep -i lock "$TMP/run2.log")"
grep -q " 0 of $TILES tiles done" <<<"$resumed" && fail "nothing had been saved before the kill: $resumed"
say "resumed on $((NODES - 1)) node(s), $NP2 ranks (odeatlas processes per node: $seen): $resumed; $(grep -o 'scan complete.*' "$TMP/run2.log")"

# 6. Bit for bit against the reference.
cmp_out=$("$PY" - "$REF" "$OUT" "$NDIR/hosts" <<'EOF' 2>&1
import sys
import h5py
import numpy as np

def datasets(path):
    out = {}
    with h5py.File(path, "r") as f:
        f.visititems(lambda n, o: out.__setitem__(n, o[()]) if isinstance(o, h5py.Dataset) else None)
    return out

a, b = datasets(sys.argv[1]), datasets(sys.argv[2])
bad = sorted(set(a) ^ set(b))
for k in sorted(set(a) & set(b) - {"progress/tile_host"}):  # the host of each tile's rank: these differ by design
    x, y = np.asarray(a[k]), np.asarray(b[k])
    if x.shape != y.shape or x.dtype != y.dtype:
        bad.append(f"{k} (shape/type)")
    elif x.dtype.kind == "f":
        if not np.array_equal(x.view(np.uint8), y.view(np.uint8)):
            bad.append(k)
    elif not np.array_equal(x, y):
        bad.append(k)
if not a or bad:
    print("differ:", ", ".join(bad) or "no datasets")
    sys.exit(1)
with h5py.File(sys.argv[2], "r") as f:
    if not (f["status"][()] >= 0).all() or not f["progress/tile_done"][()].all():
        print("the resumed atlas has problems not computed")
        sys.exit(1)
with h5py.File(sys.argv[2], "r") as f:
    hosts = set(b"".join(row) for row in f["progress/tile_host"][()])  # a character array: tiles x width
if not all(h.decode().startswith(tuple(n.split()[2] for n in open(sys.argv[3]))) for h in hosts):
    print("tile hosts are not the nodes':", hosts)
    sys.exit(1)
print(f"{len(a)} datasets identical (tile_host aside: {len(hosts)} node(s) named)")
EOF
) || fail "atlas differs from the single-process run: $cmp_out"
say "$cmp_out"

# 7. Take everything down and check that nothing is left.
trap - EXIT INT TERM
cleanup
leftover=
ip netns list | grep -q "^$PREFIX-" && leftover+=" namespaces"
ip -o link show | grep -q ": $PREFIX" && leftover+=" links"
[[ -e $TMP ]] && leftover+=" $TMP"
[[ -n $(our_pids) ]] && leftover+=" processes"
[[ -z $leftover ]] || { echo "FAIL: left behind:$leftover"; exit 1; }
say "cleaned up (namespaces, links, processes, $TMP)"
echo "netns multi-node: ok"
exit 0
