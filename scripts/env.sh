# Source me: the build/run environment. Debian's python3 first on PATH (ROS 1's python
# modules live there; another python3 earlier on PATH breaks catkin and pluginlib's cmake).
_uav_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:${PATH}"
export PYTHONNOUSERSITE=1
unset PYTHONHOME PYTHONPATH
export ROS_PYTHON_VERSION=3
if [ -f "${_uav_root}/catkin_ws/devel/setup.bash" ]; then
  # shellcheck disable=SC1091
  source "${_uav_root}/catkin_ws/devel/setup.bash"
fi
# Headless rendering through EGL on Mesa's software renderer.
export EGL_PLATFORM="${EGL_PLATFORM:-surfaceless}"
export LIBGL_ALWAYS_SOFTWARE=1
