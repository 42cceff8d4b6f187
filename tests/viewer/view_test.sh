#!/usr/bin/env bash
# The viewer test (CTest viewer_browser): `quadforce view`'s page loaded in a real browser,
# Debian's Chromium, headless, driven by playwright-core under node (tests/viewer/view_test.cjs).
# playwright-core and pngjs are installed with `npm ci` from tests/viewer/package-lock.json into
# the build tree (never the source tree).
#   view_test.sh SOURCE_DIR WORK_DIR QUADFORCE NODE NPM [CHROMIUM]
# Exits 77 (CTest: skipped), saying so, only when Chromium is not installed and cannot be:
# scripts/install-deps.sh installs it, so on a machine set up by it the test runs. A missing
# node or npm, or an npm registry that cannot be reached, fails the test.
set -euo pipefail
src=$1 work=$2 quadforce=$3 node=$4 npm=$5 chromium=${6:-/usr/bin/chromium}

die() { echo "viewer_browser: FAIL: $*" >&2; exit 1; }
if [ ! -x "$chromium" ]; then
  echo "viewer_browser: SKIPPED: no Chromium at $chromium (Debian's package chromium:" \
       "scripts/install-deps.sh installs it); the page was not tested in a browser" >&2
  exit 77
fi

. "$src/tests/support/npm_test_modules.sh"
npm_test_modules "$src/tests/viewer" "$work" "$node" "$npm" playwright-core

runs=$work/runs
rm -rf "$runs"
# 26 s of paper-force with a tool 5 cm ahead of and 10 cm above the centre of gravity and a
# tilted, turned start: roll, pitch and yaw move in the first second, the tool touches the
# ceiling, the vehicle pitches under the off-centre contact and turns in yaw from 20 s on.
"$quadforce" run paper-force --set duration=26 --set 'vehicle.tool_offset=[0.05,0,0.1]' \
  --set 'initial.attitude=[0.05,-0.03,0.3]' --out "$runs/tilted" >/dev/null
"$quadforce" view "$runs/tilted" --out "$runs/tilted.html"
# paper-altitude: no force reference (f_d 0), the run's own ceiling.
"$quadforce" run paper-altitude --trajectory npy --out "$runs/altitude" >/dev/null
"$quadforce" view "$runs/altitude"

# wall-press: a wall pressed with friction beside a ground plane (two surfaces, friction columns).
"$quadforce" run wall-press --set duration=8 --out "$runs/wall" >/dev/null
"$quadforce" view "$runs/wall"

NODE_PATH=$modules/node_modules "$node" "$src/tests/viewer/view_test.cjs" "$chromium" \
  "$runs/tilted.html" "$runs/tilted/trajectory.csv" "$runs/altitude/view.html" \
  "$runs/wall/view.html" "$runs/wall/trajectory.csv" "$work/screenshot.png"
