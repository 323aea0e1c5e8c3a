# Source this file (bash) to work with iropro: the venv first on PATH, ROS talking over loopback,
# and the catkin workspace's devel space. Scripts, tests and users all use it.
#   source tools/env.sh
_iropro_here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export IROPRO_ROOT="${IROPRO_ROOT:-$_iropro_here}"
export IROPRO_WS="${IROPRO_WS:-$IROPRO_ROOT/ws}"
export IROPRO_VENV="${IROPRO_VENV:-$IROPRO_ROOT/.venv-ros}"
unset _iropro_here
# Debian's ROS modules are visible to the venv (system site packages); pyenv's python3 must not
# come first (it cannot import rospy), and a leaked PYTHONPATH would mix the two.
unset PYTHONPATH
case ":$PATH:" in
  *":$IROPRO_VENV/bin:/usr/bin:"*) ;;
  *) export PATH="$IROPRO_VENV/bin:/usr/bin:/bin:$PATH" ;;
esac
export ROS_HOSTNAME=127.0.0.1
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
export ROS_HOME="${ROS_HOME:-$(mktemp -d /tmp/iropro-ros-home.XXXXXX)}"
if [ -f "$IROPRO_WS/devel/setup.bash" ]; then
  # /etc/catkin/profile.d reads unset variables: tolerate them while sourcing (pitfall P6).
  case $- in *u*) _iropro_u=1; set +u ;; *) _iropro_u=0 ;; esac
  # shellcheck disable=SC1091
  source "$IROPRO_WS/devel/setup.bash"
  [ "$_iropro_u" = 1 ] && set -u
  unset _iropro_u
fi
