#!/usr/bin/env bash
# Compares the speed of two quadforce binaries on one machine, in one run:
#
#   scripts/compare-speed.sh OLD_BINARY NEW_BINARY [ROUNDS]      (ROUNDS: 15 unless given)
#
# For --lanes 1 and --lanes 4 it runs `bench paper-force --json`, alternating OLD, NEW, OLD,
# NEW, ... for ROUNDS rounds, and prints a Markdown table: per lanes setting, the median wall
# time per episode of each binary (and its physics steps per second); NEW / OLD per round (NEW's
# call over OLD's just before it), their median and min-max; NEW / OLD of the medians and of
# the fastest calls; and, with valgrind installed, callgrind's instructions per physics step of
# each binary. Judge by the median of the per-round ratios: a pair of calls shares the
# machine's load of the moment, while on a busy machine the times of each binary alone can be
# bimodal and their medians 30 % apart for the same binary (docs/performance.md). Only ratios
# within one run mean anything: the same binary runs 2.5-5x faster or slower on another day's
# VM. Each round's times go to stderr; the load average at the start and the end is printed
# under the table.
#
# Instructions per physics step: one callgrind run of each binary per lanes setting at
# duration SHORT_S and one at LONG_S (one episode per lane); (I_long - I_short) divided by the
# difference of the physics steps they report, so that start-up (loading, parsing the scenario,
# building the simulator) cancels.
#
# Environment (each optional):
#   SCENARIO=paper-force   what `bench` runs
#   DURATION_S=30          episode length of the timed runs (s)
#   TARGET_S=1.5           wall time one timed call aims at; episodes are calibrated to it once,
#                          on OLD, before the first round, and both binaries run the same count
#   EPISODES_1, EPISODES_4 episodes of a timed call with 1 and 4 lanes (skip the calibration)
#   SHORT_S=10 LONG_S=30   the two callgrind durations (s)
#   CALLGRIND=1            0 skips callgrind (valgrind: `apt-get install valgrind`)
set -euo pipefail

usage() {
  awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "$0" >&2
  exit 2
}
[ $# -ge 2 ] && [ $# -le 3 ] || usage
old=$1
new=$2
rounds=${3:-15}
for b in "$old" "$new"; do
  [ -x "$b" ] || { echo "compare-speed: $b is not an executable file" >&2; exit 2; }
done
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || { echo "compare-speed: ROUNDS must be a positive integer, got '$rounds'" >&2; exit 2; }

scenario=${SCENARIO:-paper-force}
duration=${DURATION_S:-30}
target=${TARGET_S:-1.5}
short=${SHORT_S:-10}
long=${LONG_S:-30}
callgrind=${CALLGRIND:-1}
py=/usr/bin/python3

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
cut -d' ' -f1-3 /proc/loadavg >"$tmp/load-start"

# The value of key $2 in the JSON file $1.
field() { "$py" -c 'import json,sys; print(json.load(open(sys.argv[1]))[sys.argv[2]])' "$1" "$2"; }

# bench BINARY LANES EPISODES DURATION OUTFILE
bench() {
  "$1" bench "$scenario" --set "duration=$4" --episodes "$3" --lanes "$2" --json >"$5"
}

# Episodes per timed call: a probe of OLD (after one warm-up call) scaled to TARGET_S,
# a multiple of the lane count.
episodes_for() {
  local lanes=$1 probe=$((8 * $1))
  bench "$old" "$lanes" "$probe" "$duration" "$tmp/probe.json"
  bench "$old" "$lanes" "$probe" "$duration" "$tmp/probe.json"
  "$py" -c 'import sys
per, target, lanes = float(sys.argv[1]), float(sys.argv[2]), int(sys.argv[3])
print(max(lanes, round(target / per / lanes) * lanes))' \
    "$(field "$tmp/probe.json" wall_time_per_episode_s)" "$target" "$lanes"
}
episodes_1=${EPISODES_1:-$(episodes_for 1)}
episodes_4=${EPISODES_4:-$(episodes_for 4)}

echo "compare-speed: $scenario, ${duration} s episodes, $rounds rounds;" \
  "$episodes_1 episodes per call with 1 lane, $episodes_4 with 4 lanes" >&2
for ((r = 1; r <= rounds; ++r)); do
  for lanes in 1 4; do
    episodes=$episodes_1
    [ "$lanes" = 4 ] && episodes=$episodes_4
    bench "$old" "$lanes" "$episodes" "$duration" "$tmp/time-l$lanes-r$r-old.json"
    bench "$new" "$lanes" "$episodes" "$duration" "$tmp/time-l$lanes-r$r-new.json"
    "$py" -c 'import json,sys
o, n = (1e3 * json.load(open(f))["wall_time_per_episode_s"] for f in sys.argv[3:5])
print(f"compare-speed: round {sys.argv[1]}, {sys.argv[2]} lane(s): OLD {o:.3f} ms, NEW {n:.3f} ms per episode, NEW / OLD {n / o:.3f}")' \
      "$r" "$lanes" "$tmp/time-l$lanes-r$r-old.json" "$tmp/time-l$lanes-r$r-new.json" >&2
  done
done

if [ "$callgrind" = 1 ]; then
  if ! command -v valgrind >/dev/null; then
    echo "compare-speed: valgrind not found (apt-get install valgrind), or set CALLGRIND=0" >&2
    exit 1
  fi
  for which in old new; do
    binary=$old
    [ "$which" = new ] && binary=$new
    for lanes in 1 4; do
      for d in "$short" "$long"; do
        valgrind --tool=callgrind --callgrind-out-file=/dev/null \
          "$binary" bench "$scenario" --set "duration=$d" --episodes "$lanes" --lanes "$lanes" \
          --json >"$tmp/cg-l$lanes-$which-d$d.json" 2>"$tmp/cg-l$lanes-$which-d$d.log"
      done
    done
  done
  echo "compare-speed: callgrind done" >&2
fi
cut -d' ' -f1-3 /proc/loadavg >"$tmp/load-end"

"$py" - "$tmp" "$rounds" "$callgrind" "$short" "$long" "$old" "$new" <<'PY'
import json, re, statistics, sys

tmp, rounds, callgrind, short, long_, old, new = sys.argv[1:]
rounds = int(rounds)

def load(path):
    with open(path) as f:
        return json.load(f)

def instructions(lanes, which, d):
    log = open(f"{tmp}/cg-l{lanes}-{which}-d{d}.log").read()
    m = re.search(r"Collected : (\d+)", log)
    if not m:
        sys.exit(f"compare-speed: no 'Collected :' line in callgrind's log:\n{log}")
    return int(m.group(1)), load(f"{tmp}/cg-l{lanes}-{which}-d{d}.json")["steps"]

def per_step(lanes, which):
    (i0, s0), (i1, s1) = instructions(lanes, which, short), instructions(lanes, which, long_)
    if s1 <= s0:
        sys.exit(f"compare-speed: LONG_S={long_} gives no more steps than SHORT_S={short}")
    return (i1 - i0) / (s1 - s0)

print(f"OLD `{old}`, NEW `{new}`: `bench {load(f'{tmp}/time-l1-r1-old.json')['scenario']}`, "
      f"{rounds} alternating rounds (OLD, NEW, OLD, NEW, ...)")
print()
print("| lanes | episodes per call | OLD ms per episode (M steps/s) | NEW ms per episode (M steps/s) "
      "| NEW / OLD per round: median (min-max) | NEW / OLD of the medians | of the fastest calls "
      "| OLD instructions per step | NEW instructions per step | NEW / OLD |")
print("|---|---|---|---|---|---|---|---|---|---|")
for lanes in (1, 4):
    runs = {w: [load(f"{tmp}/time-l{lanes}-r{r}-{w}.json") for r in range(1, rounds + 1)]
            for w in ("old", "new")}
    steps = {w: {j["steps_per_episode"] for j in runs[w]} for w in runs}
    if steps["old"] != steps["new"] or len(steps["old"]) != 1:
        sys.exit(f"compare-speed: the binaries ran different step counts per episode: {steps}")
    ms = {w: [1e3 * j["wall_time_per_episode_s"] for j in runs[w]] for w in runs}
    rate = {w: statistics.median(j["steps_per_second"] for j in runs[w]) / 1e6 for w in runs}
    med = {w: statistics.median(ms[w]) for w in ms}
    ratios = [n / o for o, n in zip(ms["old"], ms["new"])]
    if callgrind == "1":
        ins = {w: per_step(lanes, w) for w in ("old", "new")}
        cg = f"{ins['old']:.0f} | {ins['new']:.0f} | {ins['new'] / ins['old']:.3f}"
    else:
        cg = "- | - | -"
    print(f"| {lanes} | {runs['old'][0]['episodes']} "
          f"| {med['old']:.3f} ({rate['old']:.2f}) | {med['new']:.3f} ({rate['new']:.2f}) "
          f"| **{statistics.median(ratios):.3f}** ({min(ratios):.3f}-{max(ratios):.3f}) "
          f"| {med['new'] / med['old']:.3f} | {min(ms['new']) / min(ms['old']):.3f} | {cg} |")
print()
load_start, load_end = (open(f"{tmp}/load-{k}").read().strip() for k in ("start", "end"))
print("Times: `wall_time_per_episode_s` of `bench --json` (the episodes only, not the "
      "scenario's set-up), median over the rounds; steps/s likewise from `steps_per_second`. "
      "A ratio above 1 means NEW is slower; judge by the median of the per-round ratios. Instructions per physics step (per episode step "
      f"with 4 lanes): callgrind, {long_} s minus {short} s episodes. Load average (1, 5, 15 min) "
      f"at the start {load_start}, at the end {load_end}.")
PY
