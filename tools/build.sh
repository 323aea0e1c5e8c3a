#!/usr/bin/env bash
# Builds iropro in a git-ignored catkin workspace (ws/) whose src/iropro links to this repository.
# src/iropro is a folder of links to the repository's top-level entries (not one link to the
# root): a link to the root would put ws/ inside its own package, and roslib, which walks the
# package folder following links, would then find every launch and test file forever.
# Reconfigures when needed: on the first configure (pitfall P3: env_cached.sh pins an empty
# PYTHONPATH), when the interpreter changes (P2), or when message, test or CMake files change.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/tools/env.sh"
WS="$IROPRO_WS"
PKG="$WS/src/iropro"
mkdir -p "$WS/src"
[ -L "$PKG" ] && rm "$PKG"
mkdir -p "$PKG"
for entry in "$ROOT"/*; do
  name="$(basename "$entry")"
  case "$name" in ws|reports|interfaces) continue ;; esac
  [ "$(readlink "$PKG/$name" 2>/dev/null)" = "$entry" ] || ln -sfn "$entry" "$PKG/$name"
done
for link in "$PKG"/*; do
  [ -L "$link" ] && { [ ! -e "$link" ] || [ "$(basename "$link")" = interfaces ]; } && rm "$link"
done
# The robot's message packages (interfaces/: baxter_core_msgs, control_msgs) sit beside iropro,
# unless the system already has a package of that name (then the real one is used).
for dir in "$ROOT"/interfaces/*/; do
  name="$(basename "$dir")"
  [ -f "$dir/package.xml" ] || continue
  system=""
  for prefix in /usr /opt/ros/*; do
    [ -f "$prefix/share/$name/package.xml" ] && system="$prefix" && break
  done
  if [ -n "$system" ]; then
    [ -L "$WS/src/$name" ] && rm "$WS/src/$name"
    echo "[build] $name: using the system's ($system/share/$name)"
  elif [ "$(readlink "$WS/src/$name" 2>/dev/null)" != "${dir%/}" ]; then
    ln -sfn "${dir%/}" "$WS/src/$name"
  fi
done
cd "$WS"
# Configure as on a fresh machine, without this workspace's own devel space on the prefix path:
# the install space's setup.bash must not chain to it (tools/install_check.sh checks that).
CMAKE_PREFIX_PATH="$(printf '%s' "${CMAKE_PREFIX_PATH:-}" | tr ':' '\n' \
                     | { grep -vx "$WS/devel" || true; } | paste -sd: -)"
export CMAKE_PREFIX_PATH
ARGS=(-j"${IROPRO_JOBS:-2}" -DPYTHON_EXECUTABLE="$IROPRO_VENV/bin/python3" -DCMAKE_BUILD_TYPE=Release)
LOG="$WS/build.log"

layout_hash() {
  # What catkin only notices at configure time: the file lists it globs and the CMake files.
  (cd "$ROOT" && { find msg srv action scripts test interfaces -type f 2>/dev/null | sort;
                   find . -name CMakeLists.txt -not -path './ws/*' -print0 | sort -z | xargs -0 cat;
                   find . -name package.xml -not -path './ws/*' -print0 | sort -z | xargs -0 cat;
                   cat setup.py; echo "$IROPRO_VENV"; echo "prefix path without devel";
                 } | sha1sum | cut -d' ' -f1)
}

run_make() {
  # Full output to the log; progress lines to the terminal; the log's tail on failure.
  local what="$1"; shift
  echo "[build] catkin_make $what (log: $LOG)"
  if ! catkin_make "${ARGS[@]}" "$@" >>"$LOG" 2>&1; then
    tail -60 "$LOG"
    echo "[build] ERROR: catkin_make $what failed; full log in $LOG" >&2
    exit 1
  fi
  grep -Eo '^\[ *[0-9]+%\] Built target [^ ]+' "$LOG" | tail -3 | sed 's/^/[build]   /' || true
}

: >"$LOG"
start=$(date +%s)
want="$(layout_hash)"
if [ ! -f build/CMakeCache.txt ]; then
  run_make "(first configure)"
  run_make "--force-cmake (once more, so tests see the devel space)" --force-cmake
elif [ "$(cat build/.iropro-layout 2>/dev/null)" != "$want" ]; then
  run_make "--force-cmake (files added or CMake changed)" --force-cmake
else
  run_make "(incremental)"
fi
run_make "tests (C++ test executables)" tests
echo "$want" > build/.iropro-layout
echo "[build] done in $(( $(date +%s) - start )) s"
