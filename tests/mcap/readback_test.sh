#!/usr/bin/env bash
# The MCAP read-back test (CTest mcap_readback): quadforce's MCAP export read by an independent
# reader, npm's @mcap/core under node, installed with `npm ci` from tests/mcap/package-lock.json
# into the build tree (never the source tree).
#   readback_test.sh SOURCE_DIR WORK_DIR QUADFORCE NODE NPM
# A missing node or npm, or an npm registry that cannot be reached, fails the test: it never
# skips.
set -euo pipefail
src=$1 work=$2 quadforce=$3 node=$4 npm=$5

die() { echo "mcap_readback: FAIL: $*" >&2; exit 1; }
. "$src/tests/support/npm_test_modules.sh"
npm_test_modules "$src/tests/mcap" "$work" "$node" "$npm" @mcap/core

runs=$work/runs
rm -rf "$runs"
# 12 s of paper-force: the climb, the 10 s reference step and 2 s in contact with the ceiling.
"$quadforce" run paper-force --set duration=12 --out "$runs/csv" >/dev/null
"$quadforce" run paper-force --set duration=12 --trajectory npy --out "$runs/npy" >/dev/null
"$quadforce" export "$runs/csv" --format mcap
"$quadforce" export "$runs/npy" --format mcap --out "$runs/from-npy.mcap"

# The same doubles from trajectory.npy as from trajectory.csv: the same file, byte for byte.
cmp "$runs/csv/run.mcap" "$runs/from-npy.mcap" \
  || die "the MCAP from trajectory.npy differs from the one from trajectory.csv"
echo "mcap_readback: the MCAP from trajectory.npy equals the one from trajectory.csv"

NODE_PATH=$modules/node_modules "$node" "$src/tests/mcap/read_mcap.cjs" \
  "$runs/csv/run.mcap" "$runs/csv/trajectory.csv"
