#!/usr/bin/env bash
# The main job, headless. Installs and builds first when needed, starts its own ROS master on a
# free port, and says what it did.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/tools/setup_deps.sh" || exit 1
"$ROOT/tools/build.sh" || exit 1
source "$ROOT/tools/env.sh"
# A private master on a free port, so a demo never talks to (or kills) someone else's roscore.
PORT="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$PORT"
LAUNCH="${IROPRO_DEMO_LAUNCH:-smoke.launch}"
echo "[demo] roslaunch iropro $LAUNCH $* (master on port $PORT)"
LOG="$(mktemp /tmp/iropro-demo.XXXXXX.log)"
roslaunch -p "$PORT" iropro "$LAUNCH" "$@" 2>&1 | tee "$LOG" | grep --line-buffered -E '^\[(smoke|demo)\]|ERROR|FATAL'
rc=${PIPESTATUS[0]}
if grep -q '^\[smoke\] OK' "$LOG" || grep -q '^\[demo\] DONE' "$LOG"; then
  echo "[demo] finished: the stack came up and answered (full log: $LOG)"
  exit 0
fi
echo "[demo] FAILED (roslaunch exit $rc); full log: $LOG" >&2
exit 1
