#!/bin/sh
# Runs every bench program given as an argument; each prints `BENCH <name> <value> <unit>` lines.
set -eu
for b in "$@"; do
  "$b"
done
