#!/usr/bin/env bash
# Static checks of the tree, from Debian's packages (tools/setup_deps.sh installs them):
#   catkin_lint  the catkin packages (iropro and interfaces/*), errors and warnings
#   flake8       every Python file (src/, scripts/ without suffix, test/, bench/, tools/, urdf/),
#                max line length 100 (.flake8)
#   clang-format every C++ file under src/, include/, test/ against .clang-format (no changes)
# Usage: tools/lint.sh [--fix] [--junit FILE] [FILE...]   (files: only those, with the checks
#        that apply; --fix: apply clang-format in place, flake8 and catkin_lint only report;
#        --junit: also write one JUnit test case per tool to FILE, as make test counts them)
# Ends with one line per tool and `lint: OK` or `lint: N problems`; exits 1 on problems.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
FIX=0
JUNIT=""
while [ $# -gt 0 ]; do
  case "$1" in
    --fix) FIX=1; shift ;;
    --junit) JUNIT="${2:?--junit needs a file}"; shift 2 ;;
    *) break ;;
  esac
done
for tool in catkin_lint flake8 clang-format; do
  command -v "$tool" >/dev/null || { echo "[lint] ERROR: $tool is missing (make deps)" >&2; exit 2; }
done

python_files() {
  git ls-files '*.py'
  # executables without a suffix whose first line names python
  for f in $(git ls-files scripts tools); do
    case "$f" in *.*) continue ;; esac
    head -1 "$f" 2>/dev/null | grep -q python && echo "$f"
  done
}
cpp_files() { git ls-files '*.cpp' '*.h' '*.hpp'; }
# The tree is formatted with Debian 12's clang-format 14; other major versions (Debian 13 has 19)
# lay a few constructs out differently, so there the check is skipped (said, and counted as
# skipped), not failed: the formatter's version is not a problem of the code.
CLANG_FORMAT_MAJOR=14

if [ $# -gt 0 ]; then
  PY=(); CPP=(); LINT_PKGS=0
  for f in "$@"; do
    case "$f" in
      *.cpp|*.h|*.hpp) CPP+=("$f") ;;
      *.py) PY+=("$f") ;;
      CMakeLists.txt|*/CMakeLists.txt|package.xml|*/package.xml) LINT_PKGS=1 ;;
      *) head -1 "$f" 2>/dev/null | grep -q python && PY+=("$f") ;;
    esac
  done
else
  mapfile -t PY < <(python_files | sort -u)
  mapfile -t CPP < <(cpp_files)
  LINT_PKGS=1
fi

problems=0
results=()   # tool|problems|seconds|first lines of its report (for --junit)
record() {   # record TOOL N SECONDS OUTPUT
  results+=("$1|$2|$3|$(printf '%s' "$4" | head -15)")
}
if [ "$LINT_PKGS" = 1 ]; then
  t=$(date +%s)
  # ws/src holds the packages as the build sees them (iropro's links, interfaces/*)
  [ -d ws/src/iropro ] || { echo "[lint] ERROR: no ws/src/iropro: run tools/build.sh" >&2; exit 2; }
  out="$(catkin_lint -W1 --strict -q ws/src 2>&1 | grep -v '^catkin_lint: \(cannot load rosdep\|unknown dependencies\)')"
  n=$(printf '%s' "$out" | grep -c . || true)
  [ -n "$out" ] && echo "$out"
  echo "[lint] catkin_lint: $n problems"
  record catkin_lint "$n" $(( $(date +%s) - t )) "$out"
  problems=$((problems + n))
fi
if [ ${#PY[@]} -gt 0 ]; then
  t=$(date +%s)
  out="$(flake8 "${PY[@]}" 2>&1)"
  n=$(printf '%s' "$out" | grep -c . || true)
  [ -n "$out" ] && echo "$out"
  echo "[lint] flake8: $n problems in ${#PY[@]} files"
  record flake8 "$n" $(( $(date +%s) - t )) "$out"
  problems=$((problems + n))
fi
cf_major="$(clang-format --version | grep -oE 'version [0-9]+' | grep -oE '[0-9]+' | head -1)"
if [ ${#CPP[@]} -gt 0 ] && [ "$FIX" = 0 ] && [ "$cf_major" != "$CLANG_FORMAT_MAJOR" ]; then
  echo "[lint] clang-format: skipped (version $cf_major here; the tree is formatted with" \
       "clang-format $CLANG_FORMAT_MAJOR)"
  record clang-format skipped 0 "clang-format $cf_major, the tree is formatted with $CLANG_FORMAT_MAJOR"
elif [ ${#CPP[@]} -gt 0 ]; then
  t=$(date +%s)
  if [ "$FIX" = 1 ]; then
    clang-format -i "${CPP[@]}"
    echo "[lint] clang-format: applied to ${#CPP[@]} files"
  else
    bad=0
    unformatted=""
    for f in "${CPP[@]}"; do
      d="$(clang-format "$f" | diff -u --label "$f" --label "$f (clang-format)" "$f" -)"
      if [ -n "$d" ]; then
        bad=$((bad + 1))
        unformatted+="$f"$'\n'
        echo "$d" | head -20
      fi
    done
    echo "[lint] clang-format: $bad of ${#CPP[@]} files need formatting (tools/lint.sh --fix FILE)"
    record clang-format "$bad" $(( $(date +%s) - t )) "$unformatted"
    problems=$((problems + bad))
  fi
fi
if [ -n "$JUNIT" ]; then
  python3 - "$JUNIT" "${results[@]}" <<'PY'
import sys
from xml.sax.saxutils import escape, quoteattr
out, rows = sys.argv[1], [r.split("|", 3) for r in sys.argv[2:]]
bad = sum(1 for r in rows if r[1] not in ("0", "skipped"))
skipped = sum(1 for r in rows if r[1] == "skipped")
with open(out, "w") as f:
    f.write(f'<testsuite name="lint" tests="{len(rows)}" failures="{bad}" errors="0" '
            f'skipped="{skipped}">\n')
    for tool, n, secs, report in rows:
        f.write(f'  <testcase classname="lint" name={quoteattr(tool)} time="{secs}">')
        if n == "skipped":
            f.write(f"<skipped message={quoteattr(report)}/>")
        elif n != "0":
            f.write(f"<failure message={quoteattr(f'{tool}: {n} problems')}>"
                    f"{escape(report)}</failure>")
        f.write("</testcase>\n")
    f.write("</testsuite>\n")
PY
fi
if [ "$problems" = 0 ]; then echo "lint: OK"; exit 0; fi
echo "lint: $problems problems"
exit 1
