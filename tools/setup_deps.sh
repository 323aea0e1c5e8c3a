#!/usr/bin/env bash
# Installs what iropro needs on a fresh Debian 12 (bookworm) or 13 (trixie) machine:
# Debian's ROS 1 packages (checked with dpkg, installed only when missing) and a venv
# made from Debian's python3 with --system-site-packages, so rospy, tf2 and cv2 stay visible.
# Safe to run any number of times; it does nothing when everything is present.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${IROPRO_VENV:-$ROOT/.venv-ros}"

APT_PKGS=(
  # build system and ROS core
  catkin python3-catkin-pkg libroscpp-dev python3-rospy ros-message-generation ros-message-runtime
  rosbash rosout python3-roslaunch python3-rostopic python3-rosnode python3-rosservice python3-rosparam
  python3-rostest librostest-dev libgtest-dev googletest
  # demonstrations are also saved as rosbags (docs/LEARNING.md)
  python3-rosbag
  # messages
  ros-std-msgs libstd-msgs-dev python3-std-msgs ros-std-srvs libstd-srvs-dev python3-std-srvs
  ros-geometry-msgs libgeometry-msgs-dev python3-geometry-msgs
  ros-sensor-msgs libsensor-msgs-dev python3-sensor-msgs
  ros-visualization-msgs libvisualization-msgs-dev python3-visualization-msgs
  ros-trajectory-msgs libtrajectory-msgs-dev python3-trajectory-msgs
  ros-actionlib-msgs libactionlib-msgs-dev python3-actionlib-msgs libactionlib-dev python3-actionlib
  ros-rosgraph-msgs libros-rosgraph-msgs-dev python3-rosgraph-msgs
  # transforms, kinematics, robot model
  libtf2-ros-dev python3-tf2-ros libtf2-geometry-msgs-dev python3-tf2-geometry-msgs python3-tf
  libtf2-eigen-dev libeigen3-dev ros-robot-state-publisher python3-rospkg python3-genmsg
  # perception
  libpcl-dev libpcl-conversions-dev libpcl-ros-dev libopencv-dev python3-opencv libyaml-cpp-dev
  # GUI
  rviz python3-interactive-markers libinteractive-markers-dev
  # python side
  python3-venv python3-dev python3-numpy python3-yaml python3-matplotlib
  # the core's random-use test (Hypothesis stateful testing: test/python/test_core_random_use.py)
  python3-hypothesis
  # headless screenshots of rviz and the simulator
  xvfb imagemagick xdotool x11-utils mesa-utils
  # the simulator's camera: off-screen OpenGL through EGL (Mesa's llvmpipe without a GPU)
  libegl1 libegl-mesa0 libgl1-mesa-dri
  # tools/lint.sh
  catkin-lint flake8 clang-format
)

missing=()
for p in "${APT_PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[deps] installing ${#missing[@]} Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" = 0 ] || SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  log="$(mktemp /tmp/iropro-apt.XXXXXX.log)"
  $SUDO apt-get update -qq >"$log" 2>&1 || { tail -30 "$log"; exit 1; }
  # A package name that this Debian release lacks is reported by name, not as a wall of apt text.
  unavailable=()
  for p in "${missing[@]}"; do
    apt-cache show "$p" >/dev/null 2>&1 || unavailable+=("$p")
  done
  if ((${#unavailable[@]})); then
    echo "[deps] ERROR: this Debian release has no package named: ${unavailable[*]}" >&2
    exit 1
  fi
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >>"$log" 2>&1 \
    || { tail -50 "$log"; echo "[deps] ERROR: apt-get install failed (log: $log)" >&2; exit 1; }
  echo "[deps] Debian packages installed"
else
  echo "[deps] Debian packages: all ${#APT_PKGS[@]} present"
fi

# The venv: Debian's interpreter (sees rospy), our pinned extras on top.
if [ ! -x "$VENV/bin/python3" ]; then
  echo "[deps] creating venv $VENV"
  /usr/bin/python3 -m venv --system-site-packages "$VENV"
fi
stamp="$VENV/.iropro-requirements.sha"
want="$(cat "$ROOT/tools/requirements.txt" "$ROOT/tools/constraints.txt" | sha1sum | cut -d' ' -f1)"
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "[deps] pip install into the venv (pybullet builds from source where no wheel exists, ~5 min)"
  "$VENV/bin/python3" -m pip install -q --disable-pip-version-check \
      -c "$ROOT/tools/constraints.txt" -r "$ROOT/tools/requirements.txt"
  echo "$want" > "$stamp"
else
  echo "[deps] venv up to date"
fi
"$VENV/bin/python3" - <<'PY'
import importlib, sys
bad = []
for m in ("rospy", "tf2_ros", "numpy", "cv2", "yaml", "pybullet", "pytest", "actionlib", "interactive_markers"):
    try:
        importlib.import_module(m)
    except Exception as e:  # report every broken import at once
        bad.append(f"{m}: {e}")
if bad:
    print("[deps] ERROR: these modules do not import in the venv:\n  " + "\n  ".join(bad), file=sys.stderr)
    sys.exit(1)
import numpy
print(f"[deps] venv ok: python {sys.version.split()[0]}, numpy {numpy.__version__}")
PY
