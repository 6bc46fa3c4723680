#!/usr/bin/env bash
# Filters catkin_make output: keeps progress lines, warnings and errors, drops the noise.
# Exit status is that of the build (the Makefile uses pipefail).
grep --line-buffered -vE '^(-- |Scanning dependencies|\[ *[0-9]+%\] (Built target|Generating)|make\[[0-9]+\]: (Entering|Leaving))' || true
