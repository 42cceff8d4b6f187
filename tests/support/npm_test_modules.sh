# Sourced by the tests that run node with npm packages (tests/mcap, tests/viewer). With die()
# defined (print the reason, exit 1),
#   npm_test_modules PACKAGE_DIR WORK_DIR NODE NPM PACKAGE
# node and npm exist, and WORK_DIR/node/node_modules holds PACKAGE_DIR's package-lock.json,
# installed by `npm ci` into the build tree (never the source tree), again only when the lock
# file changed (npm ci removes and reinstalls node_modules); `modules` names that directory.
# A missing node or npm, or an npm registry that cannot be reached, is a failure.
npm_test_modules() {
  local package_dir=$1 work=$2 node=$3 npm=$4 package=$5
  [ -x "$node" ] || die "node not found ($node): scripts/install-deps.sh installs nodejs and npm"
  [ -x "$npm" ] || die "npm not found ($npm): scripts/install-deps.sh installs nodejs and npm"
  modules=$work/node
  mkdir -p "$modules"
  if ! cmp -s "$package_dir/package-lock.json" "$modules/package-lock.json" \
     || [ ! -d "$modules/node_modules/$package" ]; then
    cp "$package_dir/package.json" "$package_dir/package-lock.json" "$modules/"
    (cd "$modules" && "$npm" ci --ignore-scripts --no-audit --no-fund) \
      || die "npm ci of $package_dir/package-lock.json failed in $modules (is the npm registry reachable?)"
  fi
}
