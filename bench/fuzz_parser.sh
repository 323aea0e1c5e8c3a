#!/usr/bin/env bash
# Fuzzes the PDDL reader (and, for inputs that parse, grounding and a short search) with libFuzzer,
# AddressSanitizer and UndefinedBehaviorSanitizer, for SECONDS (default 600), and prints a summary.
#   bench/fuzz_parser.sh [SECONDS]
# Installs Debian's clang and its libFuzzer runtime on first use (they are not a test dependency).
# Work files go to bench/out/fuzz/ (corpus, crash reproducers, log).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
SECONDS_TO_RUN="${1:-600}"
OUT="$ROOT/bench/out/fuzz"
mkdir -p "$OUT/corpus" "$OUT/crashes"

probe() {
  echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' >"$OUT/probe.cpp"
  clang++ -fsanitize=fuzzer "$OUT/probe.cpp" -o "$OUT/probe" >/dev/null 2>&1
}
if ! command -v clang++ >/dev/null || ! probe; then
  echo "[fuzz] installing clang and the libFuzzer runtime (Debian: clang libclang-rt-dev)"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  $SUDO apt-get install -y -qq --no-install-recommends clang libclang-rt-dev >/dev/null
  probe || { echo "[fuzz] ERROR: clang++ -fsanitize=fuzzer still does not link" >&2; exit 1; }
fi

SRC="$ROOT/src/planner"
LIB=(sexpr lifted_task pddl_parser grounder ground_task state_registry successor_generator ff_heuristic
     pair_reachability goal_agenda enforced_hill_climbing greedy_best_first_search search_limits planner)
FILES=()
for f in "${LIB[@]}"; do FILES+=("$SRC/$f.cpp"); done
echo "[fuzz] building $OUT/fuzz_parser ($(clang++ --version | head -1))"
clang++ -std=c++17 -g -O1 -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$ROOT/include" "$SRC/fuzz_parser.cpp" "${FILES[@]}" -o "$OUT/fuzz_parser" \
  2>&1 | sed 's/^/[fuzz]   /' || true
[ -x "$OUT/fuzz_parser" ] || { echo "[fuzz] ERROR: build failed" >&2; exit 1; }

# Seeds: the test fixtures, in each of the three modes.
seed() {  # seed NAME MODE FILE [FILE2]
  local out="$OUT/corpus/$1"
  printf "\\x$(printf %02x "$2")" >"$out"
  cat "$3" >>"$out"
  if [ $# -ge 4 ]; then printf '\0' >>"$out"; cat "$4" >>"$out"; fi
}
D="$ROOT/test/data"
for p in swap blocks-world-task2 blocks-world-task34 house; do
  seed "thesis-$p-problem" 1 "$D/thesis/$p.pddl"
  seed "thesis-$p-both" 2 "$D/thesis/domain.pddl" "$D/thesis/$p.pddl"
done
seed thesis-domain 0 "$D/thesis/domain.pddl"
for dom in "$D"/ipc/*/domain.pddl; do
  name="$(basename "$(dirname "$dom")")"
  seed "ipc-$name-domain" 0 "$dom"
  prob="$(ls "$(dirname "$dom")"/*.pddl | grep -v domain.pddl | head -1)"
  seed "ipc-$name-both" 2 "$dom" "$prob"
done

echo "[fuzz] running for $SECONDS_TO_RUN s (log: $OUT/fuzz.log); load average: $(cut -d' ' -f1-3 /proc/loadavg)"
set +e
(cd "$OUT" && ./fuzz_parser -max_total_time="$SECONDS_TO_RUN" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
   -artifact_prefix="$OUT/crashes/" -print_final_stats=1 corpus >"$OUT/fuzz.log" 2>&1)
rc=$?
set -e
grep -E "^#[0-9]+.*(DONE|pulse)" "$OUT/fuzz.log" | tail -2 | sed 's/^/[fuzz]   /'
grep -E "^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)" "$OUT/fuzz.log" | sed 's/^/[fuzz]   /'
crashes=$(find "$OUT/crashes" -type f | wc -l)
echo "[fuzz] corpus: $(ls "$OUT/corpus" | wc -l) inputs; crash/timeout/leak reproducers: $crashes; libFuzzer exit code $rc"
if [ "$rc" != 0 ] || [ "$crashes" != 0 ]; then
  grep -E "ERROR|SUMMARY|timeout" "$OUT/fuzz.log" | head -5 | sed 's/^/[fuzz]   /'
  echo "[fuzz] FAILED"
  exit 1
fi
echo "[fuzz] no crash, no hang"
