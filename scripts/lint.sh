#!/usr/bin/env bash
# catkin_lint on the package's own files (tracked + untracked-not-ignored), not on the
# build products that catkin_ws/ holds.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/uav_indoor_nav"
(cd "$ROOT" && git ls-files -co --exclude-standard | grep -v '^catkin_ws/' | tar -cf - -T -) | tar -xf - -C "$tmp/uav_indoor_nav"
catkin_lint -W2 "$tmp/uav_indoor_nav"
