# Sourced by test scripts. wait_for_tiles ODEATLAS ATLAS MIN [PID]: waits (up to a minute) until
# ATLAS has at least MIN tiles done; returns 1 if it never does, or if process PID (the run that
# writes the atlas) ends first. `odeatlas status` fails while the atlas is still being created:
# that is not a failure (safe under set -e).
wait_for_tiles() {
  local bin=$1 atlas=$2 min=$3 pid=${4:-} done_tiles
  for _ in $(seq 600); do
    if [ -n "$pid" ] && ! kill -0 "$pid" 2>/dev/null; then return 1; fi
    if [ -e "$atlas" ]; then
      done_tiles=$("$bin" status "$atlas" 2>/dev/null | awk '/^tiles:/{print $2}' || true)
      if [ -n "$done_tiles" ] && [ "$done_tiles" -ge "$min" ]; then return 0; fi
    fi
    sleep 0.1
  done
  return 1
}
