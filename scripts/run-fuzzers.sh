#!/usr/bin/env bash
# Runs every libFuzzer harness of fuzz/ for a bounded time (`make test-fuzz`). Each starts from a
# copy of its committed corpus (fuzz/corpus/NAME) in a temporary directory, so the repository is
# never written, and replays fuzz/regressions/NAME. Exits non-zero if any harness finds a crash,
# a sanitizer report, an undocumented exception, a timeout or runs out of memory; the input is
# kept in ARTIFACTS (default BUILD/artifacts) and named in the output.
#   scripts/run-fuzzers.sh [BUILD_DIR] [NAME...]   (default build/asan, every harness)
#   FUZZ_SECONDS=45 per harness; FUZZ_ARGS="..." passed on to each harness.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build/asan}
shift || true
harnesses=("$@")
if [ ${#harnesses[@]} -eq 0 ]; then
  harnesses=(scenario set_override sweep_spec rotor_csv sweep_file trajectory_csv trajectory_npy expression)
fi
seconds=${FUZZ_SECONDS:-45}
artifacts=${ARTIFACTS:-$build/artifacts}
mkdir -p "$artifacts"
work=$(mktemp -d "${TMPDIR:-/tmp}/quadforce-fuzz.XXXXXX")
trap 'rm -rf "$work"' EXIT

failed=()
for name in "${harnesses[@]}"; do
  binary=$build/fuzz/fuzz_$name
  if [ ! -x "$binary" ]; then
    echo "run-fuzzers: $binary is missing; build it with: cmake --build --preset asan --target quadforce_fuzzers" >&2
    exit 2
  fi
  mkdir -p "$work/$name"
  cp -R "$root/fuzz/corpus/$name/." "$work/$name/"
  options=(-max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1
           -artifact_prefix="$artifacts/$name-")
  dict=$root/fuzz/dict/$name.dict
  [ "$name" = set_override ] && dict=$root/fuzz/dict/scenario.dict
  [ -f "$dict" ] && options+=(-dict="$dict")
  # New inputs go to the first directory (the copy); the regressions are only read.
  corpora=("$work/$name")
  [ -d "$root/fuzz/regressions/$name" ] && corpora+=("$root/fuzz/regressions/$name")
  echo "run-fuzzers: $name for ${seconds} s"
  # shellcheck disable=SC2086 # FUZZ_ARGS is a list of options
  if ! "$binary" "${options[@]}" ${FUZZ_ARGS:-} "${corpora[@]}" >"$work/$name.log" 2>&1; then
    tail -n 60 "$work/$name.log" >&2
    cp "$work/$name.log" "$artifacts/$name.log"
    echo "run-fuzzers: $name FAILED; log and input in $artifacts/" >&2
    failed+=("$name")
  else
    grep -E '^stat::(number_of_executed_units|new_units_added)' "$work/$name.log" | tr '\n' ' '
    echo
  fi
done

if [ ${#failed[@]} -ne 0 ]; then
  echo "run-fuzzers: failed: ${failed[*]}" >&2
  exit 1
fi
echo "run-fuzzers: ${#harnesses[@]} harness(es), ${seconds} s each: no crash"
