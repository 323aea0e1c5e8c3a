#!/usr/bin/env bash
# Every test of iropro: Python unit tests (pytest, no master), C++ unit tests (gtest) and ROS
# integration tests (rostest) through ctest. Ends with one line: `N passed, N failed`.
# Exits non-zero when any test fails. Installs and builds first when needed.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/tools/setup_deps.sh" || exit 1
"$ROOT/tools/build.sh" || exit 1
source "$ROOT/tools/env.sh"
export ROS_HOME; ROS_HOME="$(mktemp -d /tmp/iropro-test-home.XXXXXX)"
RESULTS="$IROPRO_WS/build/test_results"
rm -rf "$RESULTS"; mkdir -p "$RESULTS/iropro"

# GUI tests (rviz, screenshots) draw on a virtual screen with software GL.
if [ -z "${DISPLAY:-}" ] && command -v Xvfb >/dev/null; then
  for n in $(seq 90 110); do [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ] || break; done
  Xvfb ":$n" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
  XVFB_PID=$!
  trap 'kill $XVFB_PID 2>/dev/null' EXIT
  export DISPLAY=":$n" LIBGL_ALWAYS_SOFTWARE=1
fi

echo "[test] python unit tests (pytest)"
python3 -m pytest "$ROOT/test/python" -q -p no:cacheprovider \
  --junitxml="$RESULTS/iropro/pytest-python.xml" -o junit_family=xunit1
rc_py=$?
[ $rc_py = 5 ] && echo "[test] ERROR: pytest collected no tests" >&2

echo "[test] C++ unit tests and ROS integration tests (ctest)"
(cd "$IROPRO_WS/build" && ctest --output-on-failure ${IROPRO_CTEST_ARGS:-})
rc_ct=$?

echo "[test] summary over $(find "$RESULTS" -name '*.xml' | wc -l) result files"
python3 "$ROOT/tools/test_summary.py" "$RESULTS"
rc_sum=$?
rm -rf "$ROS_HOME"
if [ $rc_py != 0 ] || [ $rc_ct != 0 ] || [ $rc_sum != 0 ]; then exit 1; fi
exit 0
