#!/usr/bin/env bash
# Runs the test suite, or the tests matching one ctest pattern, N times, each run from a clean
# state (a fresh ROS_HOME, no earlier results, its own virtual screen), and prints a table of
# passes per test case over the N runs. A test that does not pass N of N is flaky: find its
# cause (a deadline too tight under load, a race, an order dependence), do not retry it.
#
#   tools/repeat_tests.sh N [PATTERN]     e.g. tools/repeat_tests.sh 5 rostest
#                                              tools/repeat_tests.sh 5 core_sim
#
# PATTERN is a ctest regular expression over the registered tests (`ctest -N` in ws/build lists
# them: _ctest_iropro_pytest_*, _ctest_iropro_gtest_*, _ctest_iropro_rostest_*); without it the
# whole ctest suite runs. Every run's JUnit files are kept in the folder printed at the end
# ($IROPRO_REPEAT_DIR, default a new /tmp/iropro-repeat.XXXXXX). Exits 1 when any test case did
# not pass every run. Builds first when needed (tools/build.sh).
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { echo "usage: tools/repeat_tests.sh N [CTEST_PATTERN]" >&2; exit 2; }
N="${1:-}"; PATTERN="${2:-}"
[[ "$N" =~ ^[1-9][0-9]*$ ]] || usage
[ $# -le 2 ] || usage

"$ROOT/tools/build.sh" >/dev/null || { echo "repeat_tests: the build failed (tools/build.sh)" >&2; exit 1; }
source "$ROOT/tools/env.sh"
RESULTS="$IROPRO_WS/build/test_results"
OUT="${IROPRO_REPEAT_DIR:-$(mktemp -d /tmp/iropro-repeat.XXXXXX)}"
mkdir -p "$OUT"
if [ -n "$PATTERN" ] && ! (cd "$IROPRO_WS/build" && ctest -N -R "$PATTERN" | grep -q "Test *#"); then
  echo "repeat_tests: no registered test matches '$PATTERN' (see ctest -N in $IROPRO_WS/build)" >&2
  exit 2
fi

XVFB_PID=""
cleanup() { [ -n "$XVFB_PID" ] && kill "$XVFB_PID" 2>/dev/null; }
trap cleanup EXIT
for run in $(seq 1 "$N"); do
  # a clean state: nothing left of the run before (results, ROS logs and parameters, screen)
  rm -rf "$RESULTS"; mkdir -p "$RESULTS/iropro"
  export ROS_HOME; ROS_HOME="$(mktemp -d /tmp/iropro-test-home.XXXXXX)"
  cleanup; XVFB_PID=""
  if command -v Xvfb >/dev/null; then
    for d in $(seq 90 110); do [ -e "/tmp/.X11-unix/X$d" ] || [ -e "/tmp/.X$d-lock" ] || break; done
    Xvfb ":$d" -screen 0 1280x800x24 -nolisten tcp >/dev/null 2>&1 &
    XVFB_PID=$!
    export DISPLAY=":$d" LIBGL_ALWAYS_SOFTWARE=1
  fi
  start=$(date +%s)
  (cd "$IROPRO_WS/build" && ctest ${PATTERN:+-R "$PATTERN"} --output-on-failure) \
    > "$OUT/run-$run.log" 2>&1
  rc=$?
  mkdir -p "$OUT/run-$run"
  cp -r "$RESULTS/." "$OUT/run-$run/" 2>/dev/null
  rm -rf "$ROS_HOME"
  echo "[repeat] run $run/$N: ctest exit $rc, $(( $(date +%s) - start )) s, log $OUT/run-$run.log"
done

python3 - "$OUT" "$N" "$ROOT/tools" <<'EOF'
import glob, os, sys
out, n, tools = sys.argv[1], int(sys.argv[2]), sys.argv[3]
sys.path.insert(0, tools)
from test_summary import cases   # the same reading of JUnit files as `make test`'s summary

passes, seen, why = {}, {}, {}
for run in range(1, n + 1):
    files = sorted(glob.glob(os.path.join(out, f"run-{run}", "**", "*.xml"), recursive=True))
    for f in files:
        suite = os.path.basename(f)[:-4]
        for status, name, reason in cases(f):
            key = (suite, name)
            seen.setdefault(key, set()).add(run)
            if status in ("passed", "skipped"):
                passes[key] = passes.get(key, 0) + 1
            else:
                why.setdefault(key, []).append(f"run {run}: {reason.splitlines()[0] if reason else ''}")
if not seen:
    print("repeat_tests: no test results were written (did ctest run anything?)")
    sys.exit(1)
width = min(90, max(len(f"{s} {c}") for s, c in seen))
print(f"{'test case':{width}s}  passes")
bad = 0
for key in sorted(seen):
    p = passes.get(key, 0)
    # a case that did not report in some run (its runner crashed first) did not pass there
    mark = "" if p == n else "   <- FLAKY" if p else "   <- FAILS"
    bad += p != n
    label = f"{key[0]} {key[1]}"
    if len(label) > width:
        label = "..." + label[-(width - 3):]
    print(f"{label:{width}s}  {p}/{n}{mark}")
for key in sorted(why):
    for line in why[key]:
        print(f"  {key[0]} {key[1]}: {line[:200]}")
print(f"{len(seen)} test cases, {len(seen) - bad} passed {n} of {n}, {bad} did not"
      f" (results in {out})")
sys.exit(1 if bad else 0)
EOF
