#!/usr/bin/env bash
# Prints every number of docs/performance.md: machine, compiler and flags, the Google Benchmark
# medians, the `quadforce bench` figure, how the cost grows with episode length and count, and
# callgrind's instructions per physics step. Run on an idle machine: `make build` first.
set -euo pipefail
cd "$(dirname "$0")/.."
build=build/release
q=$build/src/quadforce/cli/quadforce

echo "## machine"
lscpu | grep -E '^(Model name|CPU\(s\)|CPU MHz|L2 cache|L3 cache)' || true
echo "compiler: $(c++ --version | head -1)"
echo "flags: $(grep -E '^CMAKE_CXX_FLAGS_RELEASE:' $build/CMakeCache.txt | cut -d= -f2) -fno-math-errno -ffp-contract=off (core)"
echo

echo "## Google Benchmark (median and coefficient of variation of 10 repetitions)"
$build/bench/quadforce_bench --benchmark_repetitions=10 --benchmark_report_aggregates_only=true \
  2>/dev/null | grep -E '_(median|cv) '
echo

echo "## quadforce bench (paper-force, 30 s at 1 kHz, output off, 200 episodes, 3 invocations)"
for lanes in 1 4; do
  for i in 1 2 3; do $q bench paper-force --set duration=30 --episodes 200 --lanes $lanes; done
done
echo

echo "## cost against episode length (52 episodes each, 1 and 4 lanes)"
for lanes in 1 4; do
  for d in 10 30 60 120; do
    $q bench paper-force --set duration=$d --episodes 52 --lanes $lanes --json |
      /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print(f'lanes $lanes, duration {$d:4d} s: {1e3*j[\"wall_time_per_episode_s\"]:8.3f} ms per episode, {j[\"steps_per_second\"]/1e6:.3f} M steps/s')"
  done
done
echo

echo "## cost against number of episodes (30 s each)"
for n in 1 10 100 1000; do
  $q bench paper-force --set duration=30 --episodes $n --json |
    /usr/bin/python3 -c "import json,sys; j=json.load(sys.stdin); print(f'episodes {$n:5d}: {j[\"wall_time_s\"]:8.3f} s in all, {1e3*j[\"wall_time_per_episode_s\"]:.3f} ms per episode')"
done
echo

echo "## sweep: 10,000 paper-force runs of 30 s, stiffness uniform:500:5000, 1 and 2 threads"
sweeps=$(mktemp -d)
for t in 1 2; do
  $q sweep paper-force --param environment.surface.stiffness=uniform:500:5000 --samples 10000 \
    --set duration=30 --seed 1 --threads $t --out $sweeps/t$t | head -1
done
cmp -s $sweeps/t1/results.csv $sweeps/t2/results.csv && echo "results.csv identical for 1 and 2 threads"
rm -rf "$sweeps"
echo

if command -v valgrind >/dev/null; then
  echo "## callgrind: instructions per physics step (30 s minus 10 s episodes, so setup cancels)"
  tmp=$(mktemp -d)
  for lanes in 1 4; do
    for d in 10 30; do
      valgrind --tool=callgrind --callgrind-out-file=$tmp/cg$d $q bench paper-force \
        --episodes $lanes --lanes $lanes --set duration=$d >/dev/null 2>$tmp/log$d
    done
    /usr/bin/python3 - "$tmp" "$lanes" <<'PY'
import re, sys
d, lanes = sys.argv[1], int(sys.argv[2])
n = [int(re.search(r"Collected : (\d+)", open(f"{d}/log{k}").read()).group(1)) for k in (10, 30)]
print(f"{lanes} lane(s): {(n[1] - n[0]) / 20000 / lanes:.0f} instructions per episode step")
PY
  done
  rm -rf "$tmp"
fi
