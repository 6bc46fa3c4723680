#!/usr/bin/env bash
# Installs every system dependency of uav_indoor_nav from Debian 12's own packages.
# Idempotent: packages already present are skipped; apt runs only when one is missing.
set -euo pipefail

PKGS=(
  # build tools
  build-essential cmake pkg-config catkin catkin-lint googletest libgtest-dev
  # ROS 1 (Debian's own packaging)
  ros-core-dev ros-message-generation ros-message-runtime rosbash rosout
  libroscpp-dev librosconsole-dev libnodeletlib-dev libnodelet-dev libnodeletlib-tools
  pluginlib-dev libtf2-dev libtf2-ros-dev libtf2-eigen-dev libtf2-msgs-dev
  librosbag-dev librosbag-storage-dev libtopic-tools-dev python3-rosbag librostest-dev python3-rostest python3-rosunit
  python3-roslaunch python3-rospy python3-rostopic python3-rosnode python3-rosparam python3-rosservice
  python3-rosgraph-msgs libros-rosgraph-msgs-dev libstd-msgs-dev libstd-srvs-dev python3-std-srvs
  libsensor-msgs-dev libgeometry-msgs-dev libnav-msgs-dev libvisualization-msgs-dev libdiagnostic-msgs-dev
  libdiagnostic-updater-dev libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  libcv-bridge-dev libcamera-calibration-parsers-dev
  libmessage-filters-dev python3-tf2-ros python3-sensor-msgs python3-nav-msgs python3-geometry-msgs python3-diagnostic-msgs python3-tf2-msgs
  # algorithm libraries
  libeigen3-dev libyaml-cpp-dev libopencv-dev libpcl-dev libceres-dev libmrpt-dev
  # headless rendering (EGL on Mesa's software renderer)
  libegl1 libgl1-mesa-dri
  # plots, rviz under Xvfb, screenshots
  python3-numpy python3-scipy python3-yaml python3-matplotlib python3-pil rviz xvfb xauth imagemagick
  # network namespaces for the two-machine test (ip netns), scripts/check_network.sh
  iproute2
  # MAVLink bridge: a virtual environment for pymavlink (mavgen), see install_venv below
  python3-venv
)

missing=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# MAVLink bridge: pymavlink (mavgen + the message definitions, and the tests' scripted autopilot)
# from PyPI into catkin_ws/venv, never into the system Python. --system-site-packages lets the
# venv's interpreter also import Debian's rospy. Idempotent: skipped when pymavlink imports.
install_venv() {
  local venv
  venv="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/catkin_ws/venv"
  if "$venv/bin/python" -c "import pymavlink" 2>/dev/null; then
    echo "install_deps: $venv has pymavlink"
    return 0
  fi
  /usr/bin/python3 -m venv --system-site-packages "$venv"
  "$venv/bin/pip" install -q pymavlink
  echo "install_deps: pymavlink installed into $venv"
}
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PKGS[@]} packages present"
  install_venv
  exit 0
fi
echo "install_deps: installing ${#missing[@]} missing packages (with what they pull in): ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
LOG=/tmp/uav_indoor_nav_apt.log
echo "install_deps: [1/3] apt-get update"
$SUDO apt-get update -qq >"$LOG" 2>&1 || {
  echo "install_deps: apt-get update failed; last lines of $LOG:" >&2
  tail -n 30 "$LOG" >&2
  exit 1
}
total=$(apt-get install -s --no-install-recommends "${missing[@]}" 2>/dev/null | grep -c '^Inst ' || true)
echo "install_deps: [2/3] downloading and [3/3] installing $total packages (log: $LOG)"
$SUDO apt-get install -y --no-install-recommends "${missing[@]}" >>"$LOG" 2>&1 &
apt_pid=$!
# One progress line every 15 s: downloaded, unpacked and configured counts (apt's own lines).
while kill -0 "$apt_pid" 2>/dev/null; do
  sleep 15 & wait $! 2>/dev/null || true
  kill -0 "$apt_pid" 2>/dev/null || break
  echo "install_deps:   downloaded $(grep -c '^Get:' "$LOG" || true)/$total," \
    "unpacked $(grep -c '^Unpacking ' "$LOG" || true)/$total, set up $(grep -c '^Setting up ' "$LOG" || true)/$total"
done
wait "$apt_pid" || {
  echo "install_deps: apt-get install failed; last lines of $LOG:" >&2
  tail -n 30 "$LOG" >&2
  exit 1
}
echo "install_deps: done ($(grep -c '^Setting up ' "$LOG" || true) packages set up)"
install_venv
