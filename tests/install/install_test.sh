#!/usr/bin/env bash
# The installed package, as a user's project sees it (issue 15, section 2):
#  1. `cmake --install` of this build into a temporary prefix;
#  2. every installed header compiles from the install (tests/install/headers), with and
#     without -mavx2, and (GCC) every quadforce class has the same size and alignment in both;
#  3. examples/feedforward_controller configured and built against the prefix twice, with the
#     default flags and with -mavx2 (as a vehicle's -march=native build would be): a public
#     struct whose layout depends on the consumer's flags shows up as different numbers;
#  4. both run paper-force with the example's controller; their trajectory.csv must be
#     identical byte for byte, and differ from the built-in `paper` kind's (the user's
#     controller really ran); the example's `paper` kind must equal the installed quadforce's.
#     The kind's parameter controller.params.feedforward_gain reaches its factory: 0 gives the
#     `paper` kind's trajectory, 1 (its default) the run without it; 2.5 is refused at its key;
#     `app schema` lists it under the kind.
#  5. (a build with QUADFORCE_BUILD_PYTHON) the Python module is installed where Debian's
#     /usr/bin/python3 looks under the prefix (PREFIX/lib/python3.<minor>/dist-packages, one of
#     site.getsitepackages([PREFIX])), imports from there and runs paper-force bit for bit as
#     the installed quadforce does.
# Usage: install_test.sh SOURCE_DIR BINARY_DIR CXX_COMPILER [COMPILER_LAUNCHER]
set -euo pipefail

source_dir=$1
binary_dir=$2
cxx=$3
launcher=${4:-}
# The example's controller kind (examples/feedforward_controller/main.cpp registers it).
kind="paper_feedforward"

work=$(mktemp -d "${TMPDIR:-/tmp}/quadforce-install-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
prefix=$work/prefix
log=$work/log

fail() {
  echo "install_test: FAIL: $*" >&2
  exit 1
}
step() { echo "install_test: $*"; }
# Runs a command quietly; on failure shows its output and fails with $1.
quiet() {
  local what=$1
  shift
  if ! "$@" >"$log" 2>&1; then
    cat "$log" >&2
    fail "$what: $*"
  fi
}

step "cmake --install $binary_dir --prefix $prefix"
quiet "install" cmake --install "$binary_dir" --prefix "$prefix"
for f in lib/cmake/quadforce/quadforce-config.cmake lib/cmake/quadforce/quadforce-config-version.cmake \
         lib/cmake/quadforce/quadforce-targets.cmake bin/quadforce include/quadforce/cli/cli.hpp; do
  [[ -e $prefix/$f ]] || fail "the install has no $f"
done
if [[ -e $prefix/include/quadforce/lanes ]]; then
  fail "the install holds the private folder include/quadforce/lanes"
fi
if grep -rl '#include "quadforce/lanes/' "$prefix/include" >"$log"; then
  fail "installed headers include lanes/ headers: $(tr '\n' ' ' <"$log")"
fi

cmake_args=(-DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx")
example_args=("${cmake_args[@]}")
[[ -n $launcher ]] && example_args+=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher")

builds=(default)
if grep -qw avx2 /proc/cpuinfo; then
  builds+=(avx2)
else
  echo "install_test: SKIPPED the -mavx2 builds: this CPU has no AVX2 (no avx2 in /proc/cpuinfo);" \
       "only the default builds are tested"
fi
flags_of() { if [[ $1 == avx2 ]]; then echo "-mavx2"; fi; }

# Every installed header, compiled in one file from the install; with GCC, the layout (size
# and alignment) of every quadforce class it defines dumped (-fdump-lang-class) per build:
# a class whose layout depends on the -m flags (an Eigen fixed-size vectorisable member, a
# vector type) differs between the default and the -mavx2 build even where no example
# touches it.
gcc_layouts=0
macros=$("$cxx" -dM -E -x c++ /dev/null)
grep -q '__GNUC__' <<<"$macros" && ! grep -q '__clang__' <<<"$macros" && gcc_layouts=1
for b in "${builds[@]}"; do
  flags=$(flags_of "$b")
  (( gcc_layouts )) && flags+=" -fdump-lang-class"
  step "every installed header compiles from the install (flags:${flags:- none})"
  # No compiler launcher here: ccache does not give back the dump of a cached compile.
  quiet "configure tests/install/headers ($b)" cmake -S "$source_dir/tests/install/headers" \
    -B "$work/headers-$b" "${cmake_args[@]}" "-DCMAKE_CXX_FLAGS=$flags"
  quiet "build tests/install/headers ($b)" cmake --build "$work/headers-$b"
  if (( gcc_layouts )); then
    dump=$(find "$work/headers-$b" -name '*.class' | head -1)
    [[ -n $dump ]] || fail "-fdump-lang-class wrote no .class file under $work/headers-$b"
    awk '/^Class /     { name = substr($0, 7); keep = (name ~ /^quadforce::/) }
         keep && /^   size=/ { print name ": " $1, $2; keep = 0 }' "$dump" | sort -u \
      >"$work/layouts-$b.txt"
    [[ -s $work/layouts-$b.txt ]] || fail "no quadforce class in the layout dump $dump"
  fi
done
if (( gcc_layouts )) && [[ -e $work/layouts-avx2.txt ]]; then
  if ! diff "$work/layouts-default.txt" "$work/layouts-avx2.txt" >"$log"; then
    cat "$log" >&2
    fail "classes of the installed headers have another size or alignment with -mavx2" \
         "(< default, > -mavx2): a consumer built with -mavx2 would misread them"
  fi
  step "  $(wc -l <"$work/layouts-default.txt") quadforce classes: same size and alignment" \
       "with and without -mavx2"
elif (( ! gcc_layouts )); then
  echo "install_test: SKIPPED the class layout comparison: $cxx is not GCC (-fdump-lang-class)"
fi

run_args=(run paper-force)
[[ -n $kind ]] && run_args+=(--set "controller.kind=$kind")
for b in "${builds[@]}"; do
  step "example built against the install (flags: $(flags_of "$b"))"
  quiet "configure the example ($b)" cmake -S "$source_dir/examples/feedforward_controller" \
    -B "$work/build-$b" "${example_args[@]}" "-DCMAKE_CXX_FLAGS=$(flags_of "$b")"
  quiet "build the example ($b)" cmake --build "$work/build-$b"
  step "  app ${run_args[*]} --out run-$b"
  quiet "run the example ($b)" "$work/build-$b/app" "${run_args[@]}" --out "$work/run-$b"
done

# Where two trajectories differ, for the message: the first differing row and column.
first_difference() {
  awk -F, 'NR == FNR { a[FNR] = $0; next }
           a[FNR] != $0 { split(a[FNR], x, ",");
                          for (i = 1; i <= NF; i++) if (x[i] != $i) {
                            printf "row %d, column %d (%s): %s vs %s", FNR, i, n[i], x[i], $i; exit }
                        }
           FNR == 1 { for (i = 1; i <= NF; i++) n[i] = $i }' "$1" "$2"
}

reference=$work/run-default/trajectory.csv
[[ -s $reference ]] || fail "the example wrote no trajectory.csv"
if [[ -d $work/run-avx2 ]]; then
  if ! cmp -s "$reference" "$work/run-avx2/trajectory.csv"; then
    fail "trajectory.csv of the -mavx2 build differs from the default build's: " \
         "$(first_difference "$reference" "$work/run-avx2/trajectory.csv")"
  fi
  step "  default and -mavx2 builds: trajectory.csv identical ($(wc -l <"$reference") lines)"
fi

step "installed quadforce run paper-force (kind paper)"
quiet "run the installed quadforce" "$prefix/bin/quadforce" run paper-force --out "$work/run-paper"
paper=$work/run-paper/trajectory.csv
if [[ -n $kind ]]; then
  if cmp -s "$reference" "$paper"; then
    fail "controller.kind=$kind gave the same trajectory.csv as the built-in paper kind:" \
         "the example's controller did not run"
  fi
  step "  $kind differs from paper: $(first_difference "$paper" "$reference")"
  quiet "run the example with kind paper" "$work/build-default/app" run paper-force \
    --set controller.kind=paper --out "$work/run-example-paper"
  paper_from_example=$work/run-example-paper/trajectory.csv
else
  # INTERIM: the bare command line must give the installed quadforce's result.
  paper_from_example=$reference
fi
if ! cmp -s "$paper" "$paper_from_example"; then
  fail "the example's paper kind differs from the installed quadforce's: " \
       "$(first_difference "$paper" "$paper_from_example")"
fi
step "  the example's paper kind equals the installed quadforce's"

if [[ -n $kind ]]; then
  # The kind's parameter reaches its factory: with no feed-forward (gain 0) the kind is the
  # paper's controller, bit for bit; at the default gain 1 it is the run above.
  app=$work/build-default/app
  step "  $kind with controller.params.feedforward_gain = 0 and = 1"
  quiet "run the example with feedforward_gain=0" "$app" "${run_args[@]}" \
    --set controller.params.feedforward_gain=0 --out "$work/run-gain0"
  cmp -s "$paper" "$work/run-gain0/trajectory.csv" ||
    fail "feedforward_gain=0 differs from the paper kind: " \
         "$(first_difference "$paper" "$work/run-gain0/trajectory.csv")"
  quiet "run the example with feedforward_gain=1" "$app" "${run_args[@]}" \
    --set controller.params.feedforward_gain=1 --out "$work/run-gain1"
  cmp -s "$reference" "$work/run-gain1/trajectory.csv" ||
    fail "feedforward_gain=1 (its default) differs from the run without it: " \
         "$(first_difference "$reference" "$work/run-gain1/trajectory.csv")"
  grep -q "^feedforward_gain: 1 *# 1$" <(sed -n 's/^ *//p' "$work/run-gain1/scenario.yaml") ||
    fail "the run's scenario.yaml does not hold controller.params.feedforward_gain: 1"
  step "  gain 0 equals the paper kind, gain 1 the default"
  if "$app" validate paper-force --set "controller.kind=$kind" \
       --set controller.params.feedforward_gain=2.5 >"$log" 2>&1; then
    fail "feedforward_gain=2.5 (out of [0, 2]) was accepted"
  fi
  grep -q "controller.params.feedforward_gain: expected a number in \[0, 2\] (1), got 2.5" "$log" ||
    fail "feedforward_gain=2.5: not the expected message: $(cat "$log")"
  # Into a file first: grep -q in a pipe may close it early, and pipefail would see app's SIGPIPE.
  "$app" schema >"$work/schema.txt" || fail "app schema failed"
  under_kind=$(grep -A1 "^  kind $kind: " "$work/schema.txt" || true)
  [[ $under_kind == *$'\n    controller.params.feedforward_gain' ]] ||
    fail "app schema does not list controller.params.feedforward_gain under its kind: $under_kind"
  step "  gain 2.5 refused at its key; app schema lists the parameter under $kind"
fi

cache_value() { sed -n "s/^$1:[A-Z]*=//p" "$binary_dir/CMakeCache.txt"; }
if [[ $(cache_value QUADFORCE_BUILD_PYTHON) == ON ]]; then
  python=$(cache_value Python3_EXECUTABLE)
  site=$("$python" -c 'import sys; print("lib/python{}.{}/dist-packages".format(*sys.version_info[:2]))')
  step "Python module in $site"
  for f in __init__.py "_quadforce$("$python" -c 'import sysconfig; print(sysconfig.get_config_var("EXT_SUFFIX"))')"; do
    [[ -e $prefix/$site/quadforce/$f ]] || fail "the install has no $site/quadforce/$f"
  done
  "$python" -c 'import site, sys; sys.exit(sys.argv[2] not in site.getsitepackages([sys.argv[1]]))' \
    "$prefix" "$prefix/$site" || fail "$prefix/$site is not where $python looks under $prefix"
  quiet "run the installed quadforce with --trajectory npy" "$prefix/bin/quadforce" run paper-force \
    --trajectory npy --out "$work/run-npy"
  # From another directory, with only the install on the path: not the build's module.
  (cd "$work" && PYTHONPATH=$prefix/$site PYTHONDONTWRITEBYTECODE=1 "$python" - "$prefix/$site" \
     "$work/run-npy/trajectory.npy" >"$log" 2>&1 <<'PY'
import os, sys
import numpy as np
import quadforce
where = os.path.dirname(quadforce.__file__)
assert where == os.path.join(sys.argv[1], "quadforce"), "imported from " + where
r = quadforce.run("paper-force")
cli = np.load(sys.argv[2])
assert r.trajectory.dtype == cli.dtype and np.array_equal(r.trajectory.view(np.uint64), cli.view(np.uint64)), \
    "the installed module's paper-force differs from the installed quadforce's"
print(len(r.trajectory), "samples")
PY
  ) || { cat "$log" >&2; fail "the installed Python module"; }
  step "  imports from the install and runs paper-force as the installed quadforce: $(cat "$log")"
fi
step "PASS"
