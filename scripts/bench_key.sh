#!/usr/bin/env bash
# The code part of a bench flight's key (scripts/bench_flights.sh, docs/bench/README.md): the first
# 10 hex digits of a sha1 over `git ls-tree -r HEAD` of what the flights run, "+uncommitted" if
# any of it differs from HEAD in the work tree.
# Usage: bench_key.sh [repository root]   (default: this script's checkout)
# Not hashed: the identification code (the bench never flies mode:=identify; its nodelet is a
# library of its own, loaded by that mode only) and, unless BENCH_ARGS names mavlink, the MAVLink
# bridge's (loaded with mavlink_loop:=true only): work on those does not make kept flights stale.
set -euo pipefail
ROOT="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
flown="src include launch config worlds cfg msg srv scripts/metrics_node.py CMakeLists.txt package.xml nodelet_plugins.xml"
notflown="src/ident/ include/uav_indoor_nav/ident/ launch/identify.launch config/identify.yaml"
case "${BENCH_ARGS:-}" in
  *mavlink*) ;;
  *) notflown="$notflown src/mavlink/ include/uav_indoor_nav/mavlink/ launch/mavlink.launch" ;;
esac
cd "$ROOT"
# ls-tree lines are "<mode> <type> <object>\t<path>": drop the paths that start with an entry.
# shellcheck disable=SC2086
rev=$(git ls-tree -r HEAD -- $flown 2>/dev/null | grep -v -F -f <(printf '\t%s\n' $notflown) | sha1sum | cut -c1-10) \
  || rev=unknown
excl=()
for x in $notflown; do excl+=(":(exclude)$x"); done
# shellcheck disable=SC2086
git diff --quiet HEAD -- $flown "${excl[@]}" 2>/dev/null || rev="$rev+uncommitted"
echo "$rev"
