#!/usr/bin/env bash
# Every test of iropro: the static checks (tools/lint.sh: catkin_lint, flake8, clang-format),
# Python unit tests (pytest, no master), C++ unit tests (gtest) and ROS integration tests
# (rostest), all through ctest (as `catkin_make run_tests` runs them), then the install space
# (tools/install_check.sh). Ends with one line: `N passed, N failed`.
# Exits non-zero when any test fails. Installs and builds first when needed.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/tools/setup_deps.sh" || exit 1
"$ROOT/tools/build.sh" || exit 1
source "$ROOT/tools/env.sh"
export ROS_HOME; ROS_HOME="$(mktemp -d /tmp/iropro-test-home.XXXXXX)"
RESULTS="$IROPRO_WS/build/test_results"
rm -rf "$RESULTS"; mkdir -p "$RESULTS/iropro"

echo "[test] lint (tools/lint.sh: catkin_lint, flake8, clang-format)"
"$ROOT/tools/lint.sh" --junit "$RESULTS/iropro/lint.xml"
rc_lint=$?

# GUI tests (rviz, screenshots) draw on a virtual screen with software GL.
if [ -z "${DISPLAY:-}" ] && command -v Xvfb >/dev/null; then
  for n in $(seq 90 110); do [ -e "/tmp/.X11-unix/X$n" ] || [ -e "/tmp/.X$n-lock" ] || break; done
  Xvfb ":$n" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
  XVFB_PID=$!
  trap 'kill $XVFB_PID 2>/dev/null' EXIT
  export DISPLAY=":$n" LIBGL_ALWAYS_SOFTWARE=1
fi

echo "[test] Python unit tests (pytest), C++ unit tests (gtest), ROS integration tests (rostest): ctest"
# pytest is registered with catkin (CMakeLists.txt), so ctest and `catkin_make run_tests` run it
(cd "$IROPRO_WS/build" && ctest --output-on-failure ${IROPRO_CTEST_ARGS:-})
rc_ct=$?

echo "[test] the install space (catkin_make install; smoke and demo launched from it alone)"
"$ROOT/tools/install_check.sh" "$RESULTS/iropro/install-space.xml"
rc_in=$?

echo "[test] summary over $(find "$RESULTS" -name '*.xml' | wc -l) result files"
python3 "$ROOT/tools/test_summary.py" "$RESULTS"
rc_sum=$?
rm -rf "$ROS_HOME"
if [ $rc_lint != 0 ] || [ $rc_ct != 0 ] || [ $rc_in != 0 ] || [ $rc_sum != 0 ]; then exit 1; fi
exit 0
