#!/usr/bin/env bash
# The main job, headless: every scenario in scenarios/ through the whole stack (demo.launch).
# Installs and builds first when needed, starts its own ROS master on a free port, and says
# where the report is. Extra arguments go to roslaunch (e.g. scenario:=FILE report:=DIR).
# IROPRO_DEMO_LAUNCH=smoke.launch only checks that the stack comes up.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/tools/setup_deps.sh" || exit 1
"$ROOT/tools/build.sh" || exit 1
source "$ROOT/tools/env.sh"
# A private master on a free port, so a demo never talks to (or kills) someone else's roscore.
PORT="$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')"
export ROS_MASTER_URI="http://127.0.0.1:$PORT"
LAUNCH="${IROPRO_DEMO_LAUNCH:-demo.launch}"
# the report folder's default: the checkout's reports/ (run_scenario alone uses $ROS_HOME/reports)
export IROPRO_REPORTS="${IROPRO_REPORTS:-$ROOT/reports}"
# GL for the simulator's camera: software rendering, no screen needed.
export LIBGL_ALWAYS_SOFTWARE=1
echo "[demo] roslaunch iropro $LAUNCH $* (master on port $PORT)"
LOG="$(mktemp /tmp/iropro-demo.XXXXXX.log)"
start=$(date +%s)
# run_scenario is required="true": when it ends, roslaunch stops the stack and exits.
roslaunch -p "$PORT" iropro "$LAUNCH" "$@" 2>&1 | tee "$LOG" \
  | grep --line-buffered -E '^\[(smoke|demo)\]|ERROR|FATAL'
rc=${PIPESTATUS[0]}
took=$(( $(date +%s) - start ))
report="$(sed -n 's/^\[demo\] report: //p' "$LOG" | tail -1)"
final="$(grep -E '^\[demo\] (DONE|ERROR)' "$LOG" | tail -1)"
if [ "$LAUNCH" = smoke.launch ] && grep -q '^\[smoke\] OK' "$LOG"; then
  echo "[demo] finished: the stack came up and answered (full log: $LOG)"
  exit 0
fi
if [[ "$final" == "[demo] DONE:"* ]]; then
  echo "[demo] finished in $((took / 60)) min $((took % 60)) s: every task as its scenario expects"
  echo "[demo] report: ${report:-none} (full log: $LOG)"
  exit 0
fi
echo "[demo] FAILED (roslaunch exit $rc): ${final:-run_scenario gave no final line}" >&2
[ -n "$report" ] && echo "[demo] report: $report" >&2
echo "[demo] full log: $LOG" >&2
exit 1
