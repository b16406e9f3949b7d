#!/usr/bin/env bash
# The main job: install what is needed, build, start the env server on loopback, run an agent
# against it over the socket, and stop the server.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"

log=$(mktemp -d)/server.log
"$root/build/server/liftgym" serve --bind "tcp://127.0.0.1:*" >"$log.out" 2>"$log" &
server=$!
trap 'kill $server 2>/dev/null; wait $server 2>/dev/null || true' EXIT
# The server prints its endpoint once bound.
for _ in $(seq 100); do
  endpoint=$(sed -n 's/^listening on //p' "$log.out")
  [ -n "$endpoint" ] && break
  sleep 0.1
done
[ -n "${endpoint:-}" ] || { echo "demo: the server did not start:"; cat "$log"; exit 1; }
echo "demo: server listening on $endpoint (log: $log)"
"$root/build/agents/push_agent" --endpoint "$endpoint" --seed "${SEED:-7}" --episodes "${EPISODES:-2}"
