#!/usr/bin/env bash
# Makes catkin_ws/src/uav_indoor_nav link back to the package: a directory holding one symlink
# per top-level entry of the repository (not one symlink to the root, which would loop:
# roslaunch's resource search walks the package with followlinks=True and would find every
# launch file ~40 times through catkin_ws/src/uav_indoor_nav/catkin_ws/...). Idempotent.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PKG="$ROOT/catkin_ws/src/uav_indoor_nav"
if [ -L "$PKG" ]; then rm -f "$PKG"; fi
mkdir -p "$PKG"
shopt -s nullglob
for entry in "$ROOT"/*; do
  name=$(basename "$entry")
  case "$name" in catkin_ws|results) continue ;; esac
  [ -L "$PKG/$name" ] || ln -s "../../../$name" "$PKG/$name"
done
# Drop links whose target went away.
for link in "$PKG"/*; do
  [ -e "$link" ] || rm -f "$link"
done
