#!/usr/bin/env bash
# The install space, checked from itself alone: `catkin_make install` into ws/install, then, in
# an environment that knows nothing of the checkout or the devel space (env -i, only
# <prefix>/setup.bash sourced, run from /tmp):
#   1. iropro's Python package and data come from the install prefix;
#   2. `roslaunch iropro smoke.launch` prints [smoke] OK;
#   3. `roslaunch iropro demo.launch scenario:=<an installed scenario>` finishes DONE.
# Prints one line per check; with a file argument also writes them as JUnit XML there (make
# test counts them). Exits non-zero when a check fails. Needs tools/build.sh to have run.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/tools/env.sh"
XML="${1:-}"
WS="$IROPRO_WS"
PREFIX="$WS/install"
SCENARIO="${IROPRO_INSTALL_SCENARIO:-72-1-move-base.yaml}"
LOG="$WS/install_check.log"
TMP="$(mktemp -d /tmp/iropro-install-check.XXXXXX)"
trap 'rm -rf "$TMP"' EXIT
: >"$LOG"
results=()   # "name|status|seconds|message"

record() { results+=("$1|$2|$3|$4"); echo "[install] $1: $2${4:+ ($4)} in $3 s"; }

free_port() {
  python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# Run a command with only the install space sourced.
clean() {
  env -i HOME="$HOME" USER="${USER:-iropro}" PATH="$IROPRO_VENV/bin:/usr/bin:/bin" \
    ROS_HOSTNAME=127.0.0.1 ROS_HOME="$TMP/ros_home" LIBGL_ALWAYS_SOFTWARE=1 \
    bash -c "set +u; source '$PREFIX/setup.bash'; set -u; cd '$TMP'; $1"
}

start=$(date +%s)
echo "[install] catkin_make install (log: $LOG)"
if (cd "$WS" && catkin_make -j"${IROPRO_JOBS:-2}" -DPYTHON_EXECUTABLE="$IROPRO_VENV/bin/python3" \
      -DCMAKE_BUILD_TYPE=Release install >>"$LOG" 2>&1); then
  record install passed $(( $(date +%s) - start )) ""
else
  tail -40 "$LOG"
  record install failed $(( $(date +%s) - start )) "catkin_make install failed; see $LOG"
fi

if [ -f "$PREFIX/setup.bash" ]; then
  t=$(date +%s)
  where="$(clean "python3 -c 'import iropro, rospkg; print(iropro.__file__); print(iropro.share_dir()); print(rospkg.RosPack().get_path(\"iropro\"))'" 2>>"$LOG")"
  echo "$where" >>"$LOG"
  paths="$(clean 'echo "$ROS_PACKAGE_PATH:$CMAKE_PREFIX_PATH:${PYTHONPATH:-}"' 2>>"$LOG")"
  echo "paths: $paths" >>"$LOG"
  if echo "$paths" | tr ':' '\n' | grep -q "^$WS/\(devel\|src\)"; then
    record "python and data from the prefix" failed 0 \
      "$PREFIX/setup.bash chains to the devel space ($paths): reconfigure (rm -rf ws/build)"
  elif [ "$(echo "$where" | grep -c "^$PREFIX/")" = 3 ]; then
    record "python and data from the prefix" passed $(( $(date +%s) - t )) ""
  else
    record "python and data from the prefix" failed $(( $(date +%s) - t )) \
      "iropro resolves outside $PREFIX: $(echo "$where" | tr '\n' ' ')"
  fi

  t=$(date +%s)
  port="$(free_port)"
  clean "timeout 120 roslaunch -p $port iropro smoke.launch" >"$TMP/smoke.log" 2>&1
  cat "$TMP/smoke.log" >>"$LOG"
  if grep -q '^\[smoke\] OK' "$TMP/smoke.log"; then
    record "smoke.launch" passed $(( $(date +%s) - t )) ""
  else
    record "smoke.launch" failed $(( $(date +%s) - t )) \
      "no [smoke] OK: $(grep -E 'ERROR|FATAL|smoke' "$TMP/smoke.log" | tail -3 | tr '\n' ' ')"
  fi

  t=$(date +%s)
  port="$(free_port)"
  scen="$PREFIX/share/iropro/scenarios/$SCENARIO"
  clean "timeout 600 roslaunch -p $port iropro demo.launch scenario:=$scen report:=$TMP/report" \
    >"$TMP/demo.log" 2>&1
  cat "$TMP/demo.log" >>"$LOG"
  if grep -q '^\[demo\] DONE:' "$TMP/demo.log"; then
    record "demo.launch $SCENARIO" passed $(( $(date +%s) - t )) ""
  else
    record "demo.launch $SCENARIO" failed $(( $(date +%s) - t )) \
      "no [demo] DONE: $(grep -E '^\[demo\]|ERROR|FATAL' "$TMP/demo.log" | tail -3 | tr '\n' ' ')"
  fi
fi

failed=0
for r in "${results[@]}"; do [ "$(echo "$r" | cut -d'|' -f2)" = passed ] || failed=$((failed + 1)); done
if [ -n "$XML" ]; then
  python3 - "$XML" "${results[@]}" <<'PY'
import sys
from xml.sax.saxutils import quoteattr
out, rows = sys.argv[1], [r.split("|", 3) for r in sys.argv[2:]]
bad = sum(1 for r in rows if r[1] != "passed")
with open(out, "w") as f:
    f.write(f'<testsuite name="install_space" tests="{len(rows)}" failures="{bad}" errors="0">\n')
    for name, status, secs, msg in rows:
        f.write(f'  <testcase classname="install_space" name={quoteattr(name)} time="{secs}">')
        if status != "passed":
            f.write(f"<failure message={quoteattr(msg)}/>")
        f.write("</testcase>\n")
    f.write("</testsuite>\n")
PY
fi
echo "[install] $(( ${#results[@]} - failed )) of ${#results[@]} checks passed in $(( $(date +%s) - start )) s"
[ "$failed" = 0 ]
