#!/usr/bin/env bash
# Static checks of the tree, from Debian's packages (tools/setup_deps.sh installs them):
#   catkin_lint  the catkin packages (iropro and interfaces/*), errors and warnings
#   flake8       every Python file (src/, scripts/ without suffix, test/, bench/, tools/, urdf/),
#                max line length 100 (.flake8)
#   clang-format every C++ file under src/, include/, test/ against .clang-format (no changes)
# Usage: tools/lint.sh [--fix] [FILE...]   (files: only those, with the checks that apply;
#        --fix: apply clang-format in place; flake8 and catkin_lint only report)
# Ends with one line per tool and `lint: OK` or `lint: N problems`; exits 1 on problems.
set -uo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
FIX=0
if [ "${1:-}" = "--fix" ]; then FIX=1; shift; fi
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
if [ "$LINT_PKGS" = 1 ]; then
  # ws/src holds the packages as the build sees them (iropro's links, interfaces/*)
  [ -d ws/src/iropro ] || { echo "[lint] ERROR: no ws/src/iropro: run tools/build.sh" >&2; exit 2; }
  out="$(catkin_lint -W1 --strict -q ws/src 2>&1 | grep -v '^catkin_lint: \(cannot load rosdep\|unknown dependencies\)')"
  n=$(printf '%s' "$out" | grep -c . || true)
  [ -n "$out" ] && echo "$out"
  echo "[lint] catkin_lint: $n problems"
  problems=$((problems + n))
fi
if [ ${#PY[@]} -gt 0 ]; then
  out="$(flake8 "${PY[@]}" 2>&1)"
  n=$(printf '%s' "$out" | grep -c . || true)
  [ -n "$out" ] && echo "$out"
  echo "[lint] flake8: $n problems in ${#PY[@]} files"
  problems=$((problems + n))
fi
if [ ${#CPP[@]} -gt 0 ]; then
  if [ "$FIX" = 1 ]; then
    clang-format -i "${CPP[@]}"
    echo "[lint] clang-format: applied to ${#CPP[@]} files"
  else
    bad=0
    for f in "${CPP[@]}"; do
      d="$(clang-format "$f" | diff -u --label "$f" --label "$f (clang-format)" "$f" -)"
      if [ -n "$d" ]; then
        bad=$((bad + 1))
        echo "$d" | head -20
      fi
    done
    echo "[lint] clang-format: $bad of ${#CPP[@]} files need formatting (tools/lint.sh --fix FILE)"
    problems=$((problems + bad))
  fi
fi
if [ "$problems" = 0 ]; then echo "lint: OK"; exit 0; fi
echo "lint: $problems problems"
exit 1
