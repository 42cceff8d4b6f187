#!/usr/bin/env bash
# Runs docs/sweeps.md's SLURM recipe for real (`make test-slurm`): installs Debian's slurm-wlm
# and munge (scripts/install-deps.sh slurm), starts munged, slurmctld and slurmd for one node on
# localhost from a slurm.conf in a temporary directory, and
#   recipe:  submits the doc's job array and its merge as written (scaled down) and checks that
#            the merged results.csv is byte for byte the unsharded sweep's;
#   preempt: stops both tasks of a longer array mid-run (one's quadforce killed with SIGKILL,
#            one scancelled: SIGTERM, as SLURM preempts), resubmits them with the same command
#            plus --resume, and checks the merge again.
# Everything it starts is stopped at the end, on failure too; a failure prints the daemons'
# logs and the jobs' outputs. Needs root (it re-runs itself through sudo).
#
# usage: tests/slurm/run-slurm-test.sh [--stages recipe,preempt] [--keep] [QUADFORCE]
#   QUADFORCE  the CLI to test (default build/release/src/quadforce/cli/quadforce)
#   --stages   which stages to run, comma-separated (default: recipe,preempt)
#   --keep     keep the temporary directory (configuration, logs, job outputs, results)
# The temporary directory is made in $TMPDIR (default /tmp), which must allow executables.
set -euo pipefail

repo=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
stages=recipe,preempt
keep=0
quadforce=$repo/build/release/src/quadforce/cli/quadforce
while [ $# -gt 0 ]; do
  case "$1" in
    --stages) stages=${2:?--stages needs a value}; shift 2 ;;
    --stages=*) stages=${1#--stages=}; shift ;;
    --keep) keep=1; shift ;;
    -h|--help) sed -n '2,17p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) echo "run-slurm-test: unknown option '$1'" >&2; exit 1 ;;
    *) quadforce=$1; shift ;;
  esac
done
for s in ${stages//,/ }; do
  case "$s" in
    recipe|preempt) ;;
    *) echo "run-slurm-test: --stages: unknown stage '$s' (expected recipe, preempt)" >&2; exit 1 ;;
  esac
done
if [ ! -x "$quadforce" ]; then
  echo "run-slurm-test: $quadforce: no such executable (build it: make test-slurm does)" >&2
  exit 1
fi
quadforce=$(cd "$(dirname "$quadforce")" && pwd)/$(basename "$quadforce")
# The preempt stage needs `quadforce sweep --resume`: say so before starting anything.
if [[ ",$stages," == *,preempt,* ]] && ! "$quadforce" sweep --help | grep -q -- '--resume'; then
  echo "run-slurm-test: '$quadforce sweep' has no --resume, which the preempt stage needs (--stages recipe runs without it)" >&2
  exit 1
fi

# The sizes. The doc's array has 16 shards of 8 CPUs and 10000 samples of 30 s; this machine
# may have 2 CPUs, so each test sweep is small, its shards one CPU each.
recipe_shards=4 recipe_samples=40 recipe_duration=2
# preempt: shards long enough (several seconds each on one CPU) to be cancelled mid-run.
preempt_shards=2 preempt_samples=4000 preempt_duration=30
# Bounds of every wait, in seconds, and of the whole test: nothing here may hang.
daemon_timeout=30 recipe_timeout=120 preempt_timeout=240 total_timeout=540
ports=(16817 16818)  # slurmctld, slurmd: not SLURM's defaults, so a real SLURM is left alone

log() { printf '[slurm-test %3ds] %s\n' "$SECONDS" "$*"; }
failed=0
fail() { printf '[slurm-test %3ds] FAIL: %s\n' "$SECONDS" "$*" >&2; failed=1; exit 1; }
# A command that stops the test through set -e says which one it was (in teardown).
set -E
trap 'error_at="line $LINENO: $BASH_COMMAND (exit status $?)"' ERR
error_at=

# --- the recipe, as docs/sweeps.md writes it ----------------------------------------------
doc=$repo/docs/sweeps.md

# Prints the fenced sh block of docs/sweeps.md that contains the fixed string $1.
doc_block() {
  awk -v needle="$1" '
    /^```sh$/ { inside = 1; text = ""; next }
    /^```$/ && inside { inside = 0; if (index(text, needle)) { printf "%s", text; found = 1; exit } next }
    inside { text = text $0 "\n" }
    END { exit found ? 0 : 1 }' "$doc" ||
    fail "docs/sweeps.md has no sh block with '$1' (the SLURM recipe this test runs)"
}

# Replaces the fixed string $2 by $3 in the text $1, which must hold it exactly once.
replace_once() {
  local text=$1 from=$2 to=$3
  local count
  count=$(grep -oF -- "$from" <<<"$text" | wc -l)
  [ "$count" -eq 1 ] ||
    fail "docs/sweeps.md's SLURM recipe holds '$from' $count times, expected once (scaling it down needs it)"
  printf '%s' "${text/"$from"/"$to"}"
}


# The doc's array script with its sizes replaced: shards, CPUs per task, samples, duration.
scaled_array() {
  local shards=$1 samples=$2 duration=$3 text=$doc_array
  text=$(replace_once "$text" '#SBATCH --array=0-15' "#SBATCH --array=0-$((shards - 1))")
  text=$(replace_once "$text" '#SBATCH --cpus-per-task=8' '#SBATCH --cpus-per-task=1')
  text=$(replace_once "$text" '--samples 10000 ' "--samples $samples ")
  text=$(replace_once "$text" '--set duration=30 ' "--set duration=$duration ")
  text=$(replace_once "$text" '${SLURM_ARRAY_TASK_ID}/16 ' "\${SLURM_ARRAY_TASK_ID}/$shards ")
  printf '%s\n' "$text"
}

# The array script's quadforce command without its shard: the whole sweep, into DIR ($2).
unsharded_command() {
  local text=$1 out=$2
  text=$(grep -v '^#' <<<"$text" | sed -e ':a' -e '/\\$/N; s/\\\n//; ta')  # one line
  text=$(sed -E 's| --shard \$\{SLURM_ARRAY_TASK_ID\}/[0-9]+||' <<<"$text")
  if grep -q -- '--shard' <<<"$text"; then
    fail "docs/sweeps.md's SLURM recipe: no '--shard \${SLURM_ARRAY_TASK_ID}/N' to drop for the unsharded sweep"
  fi
  replace_once "$text" '--out shard-${SLURM_ARRAY_TASK_ID}' "--out $out"
}

# Read and scale the recipe now, so that a changed doc fails before anything is installed.
doc_array=$(doc_block '#SBATCH --array=')
doc_submit=$(doc_block 'sbatch --dependency=afterok:')
scaled_array "$recipe_shards" "$recipe_samples" "$recipe_duration" >/dev/null
unsharded_command "$doc_array" unsharded >/dev/null

# slurmd runs jobs as their submitter and must be root; so must the test that starts it.
if [ "$(id -u)" -ne 0 ]; then
  if command -v sudo >/dev/null 2>&1; then
    exec sudo -- "${BASH_SOURCE[0]}" --stages "$stages" $([ "$keep" = 1 ] && echo --keep) "$quadforce"
  fi
  echo "run-slurm-test: needs root (slurmd runs jobs as their user) and there is no sudo" >&2
  exit 1
fi

# --- 1. packages --------------------------------------------------------------------------
log "installing what is missing (scripts/install-deps.sh slurm)"
"$repo/scripts/install-deps.sh" slurm

# --- 2. a one-node cluster in a temporary directory ---------------------------------------
daemon_pids=()
slurm_started=0  # the slurm clients wait up to a minute for a controller that is not there
child=           # the unsharded sweep while it runs

# Runs "$@" in the background and waits for it: a signal to the test then stops it at once
# (bash runs traps only between foreground commands), and the teardown stops the child.
run_child() {
  "$@" &
  child=$!
  local status=0
  wait "$child" || status=$?
  child=
  return "$status"
}

print_diagnostics() {
  echo "=============== diagnostics (temporary directory $tmp) ===============" >&2
  if [ "$slurm_started" = 1 ]; then
    for cmd in "sinfo -N -l" "squeue -l" "scontrol show jobs"; do
      echo "--- $cmd" >&2
      timeout 10 $cmd >&2 2>&1 || true
    done
  fi
  # The daemons' logs, the jobs' outputs; then the daemons' stderr (the same lines as their
  # logs, but also what they said before they could open them).
  for f in "$tmp"/log/*.log "$tmp"/recipe/*.out "$tmp"/preempt/*.out "$tmp"/log/*.stderr; do
    [ -f "$f" ] || continue
    local lines=60
    case "$f" in *.stderr) lines=15 ;; esac
    echo "--- $f (last $lines lines)" >&2
    tail -n "$lines" "$f" >&2
  done
}

teardown() {
  local status=$?
  set +e
  trap '' INT TERM  # a second Ctrl-C must not leave the daemons running
  if [ "$status" -ne 0 ]; then
    print_diagnostics
    if [ "$failed" = 0 ] && [ -n "$error_at" ]; then
      printf '[slurm-test %3ds] FAIL: %s\n' "$SECONDS" "$error_at" >&2
    fi
  fi
  if [ -n "$child" ]; then
    kill -TERM "$child" 2>/dev/null
    wait "$child" 2>/dev/null
  fi
  if [ "$slurm_started" = 1 ] && [ -n "$(timeout 10 squeue -h -o %i 2>/dev/null)" ]; then
    timeout 10 scancel --quiet $(timeout 10 squeue -h -o %A | sort -u) 2>/dev/null
    for _ in $(seq 20); do  # let slurmd end the jobs' steps before it stops itself
      [ -z "$(timeout 10 squeue -h -o %i 2>/dev/null)" ] && break
      sleep 1
    done
  fi
  local pid
  for pid in "${daemon_pids[@]}"; do kill -TERM "$pid" 2>/dev/null; done
  for pid in "${daemon_pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  # What the jobs left (a slurmstepd, a job's shell or quadforce whose job could not be
  # cancelled): every process working in $tmp is this test's.
  cd /
  for pid in $(ls /proc | grep -E '^[0-9]+$'); do
    [ "$pid" = $$ ] && continue
    case "$(readlink "/proc/$pid/cwd" 2>/dev/null)" in
      "$tmp"|"$tmp"/*) echo "run-slurm-test: killing leftover $(cat "/proc/$pid/comm" 2>/dev/null) (pid $pid)" >&2
                       kill -KILL "$pid" 2>/dev/null ;;
    esac
  done
  if [ "$keep" = 1 ] || [ "$status" -ne 0 ]; then
    echo "run-slurm-test: kept $tmp" >&2
  else
    rm -rf "$tmp"
  fi
  if [ "$status" -eq 0 ]; then log "PASS ($SECONDS s)"; fi
  exit "$status"
}
trap 'exit 130' INT
trap 'exit 143' TERM

# Waits until "$@" succeeds, at most $1 seconds (then fails naming $2); fails at once if a
# daemon started here has died.
wait_for() {
  local seconds=$1 what=$2
  shift 2
  local deadline=$((SECONDS + seconds)) pid
  until "$@"; do
    for pid in "${daemon_pids[@]}"; do
      kill -0 "$pid" 2>/dev/null || fail "a daemon (pid $pid: $(daemon_name "$pid")) has exited, waiting for $what"
    done
    [ "$SECONDS" -lt "$deadline" ] || fail "no $what after $seconds s"
    [ "$SECONDS" -lt "$total_timeout" ] || fail "no $what, and the test has run for $total_timeout s"
    sleep 0.5
  done
}
declare -A daemon_names=()
daemon_name() { echo "${daemon_names[$1]:-?}"; }
started() { daemon_pids+=("$1"); daemon_names[$1]=$2; }

tmp=$(mktemp -d "${TMPDIR:-/tmp}/quadforce-slurm.XXXXXX")  # jobs' scripts run from it: not noexec
trap teardown EXIT
mkdir -p "$tmp"/{etc,log,run,state,spool,munge,recipe,preempt}
# munged: its socket's directories must be searchable by all, its key readable by root only.
chmod 0755 "$tmp" "$tmp/munge"
export SLURM_CONF=$tmp/etc/slurm.conf  # every client (sbatch, squeue, ...) and job uses it

log "starting munged (socket $tmp/munge/munge.socket.2)"
mungekey --create --keyfile="$tmp/munge/munge.key"
munged --foreground --socket="$tmp/munge/munge.socket.2" --key-file="$tmp/munge/munge.key" \
  --log-file="$tmp/log/munged.log" --pid-file="$tmp/run/munged.pid" \
  --seed-file="$tmp/munge/munged.seed" >>"$tmp/log/munged.stderr" 2>&1 &
started $! munged
munge_works() { munge -n -S "$tmp/munge/munge.socket.2" 2>/dev/null | unmunge -S "$tmp/munge/munge.socket.2" >/dev/null 2>&1; }
wait_for "$daemon_timeout" "working munged (munge -n | unmunge)" munge_works

# The node as slurmd sees it (CPUs, sockets, cores, threads, memory), so slurmd accepts it.
node_hardware=$(slurmd -C | head -n 1 | tr ' ' '\n' | grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' | tr '\n' ' ')
host=$(hostname -s)
cat >"$SLURM_CONF" <<EOF
# A one-node SLURM for tests/slurm/run-slurm-test.sh; everything under $tmp.
ClusterName=quadforce-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=${ports[0]}
SlurmdPort=${ports[1]}
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket.2
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/run/slurmctld.pid
SlurmdPidFile=$tmp/run/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No systemd and no cgroups here: track processes through /proc; bind each task to its CPUs
# with sched_setaffinity (task/affinity), as a cluster does, so --cpus-per-task reaches quadforce.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/affinity
JobAcctGatherType=jobacct_gather/none
# No accounting database (so no sacct); each finished job gets a line in jobcomp.log instead.
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$tmp/log/jobcomp.log
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
# scancel: SIGTERM, then SIGKILL after KillWait seconds (SLURM's preemption and time limit too).
KillWait=5
NodeName=qfnode NodeHostname=$host NodeAddr=127.0.0.1 ${node_hardware}State=UNKNOWN
PartitionName=qftest Nodes=qfnode Default=YES MaxTime=INFINITE State=UP
EOF
log "slurm.conf: node qfnode with ${node_hardware}"

log "starting slurmctld and slurmd"
# Started in $tmp/run: what they fork (slurmstepd) works there, so the teardown can find it.
(cd "$tmp/run" && exec slurmctld -D -c -f "$SLURM_CONF") >>"$tmp/log/slurmctld.stderr" 2>&1 &
started $! slurmctld
slurm_started=1
wait_for "$daemon_timeout" "answer from slurmctld (scontrol ping)" \
  bash -c 'scontrol ping 2>/dev/null | grep -q "is UP"'
(cd "$tmp/run" && exec slurmd -D -N qfnode -f "$SLURM_CONF") >>"$tmp/log/slurmd.stderr" 2>&1 &
started $! slurmd
node_idle() { [ "$(sinfo -h -n qfnode -o %T 2>/dev/null)" = idle ]; }
wait_for "$daemon_timeout" "idle node (sinfo -n qfnode)" node_idle
log "node qfnode is idle"

# The ids in sbatch's answer "Submitted batch job N" (or --parsable's "N[;cluster]").
job_id_of() { grep -oE '^(Submitted batch job )?[0-9]+' <<<"$1" | grep -oE '[0-9]+$' | head -n 1; }

job_states() {  # one line per job (array tasks one each): id, state, exit code, reason
  scontrol -o show job "$1" 2>/dev/null |
    sed -E 's/^JobId=([0-9]+) (ArrayJobId=([0-9]+) ArrayTaskId=([0-9]+) )?.*JobState=([A-Z_]+) Reason=([^ ]*) .*ExitCode=([0-9:]+).*/job \1 \3_\4 \5 exit \7 reason \6/; s/ _ / /'
}

# Waits until job $1 (and, for an array, each of its tasks) has left the queue.
wait_job_done() {
  local id=$1 seconds=$2
  job_gone() {  # squeue's error when the controller does not answer is not "gone"
    local out
    out=$(squeue -h -j "$id" -o %i 2>&1) || {
      grep -q 'Invalid job id' <<<"$out" || fail "squeue -j $id: $out"
      return 0
    }
    [ -z "$out" ]
  }
  wait_for "$seconds" "end of job $id" job_gone
}

# Checks that every job or task of $1 is COMPLETED with exit code 0:0, printing their states.
expect_completed() {
  local states
  states=$(job_states "$1") || fail "scontrol show job $1 failed"
  [ -n "$states" ] || fail "scontrol knows no job $1"
  printf '%s\n' "$states" | sed 's/^/    /'
  if grep -v ' COMPLETED exit 0:0 ' <<<"$states" >/dev/null; then
    fail "job $1 did not complete with exit 0 (above)"
  fi
}

expect_same_file() {
  cmp -- "$1" "$2" || fail "$1 differs from $2 (the unsharded sweep's)"
  log "  $(basename "$(dirname "$1")")/$(basename "$1") == $(basename "$(dirname "$2")")/$(basename "$2") ($(wc -l <"$1") lines, $(md5sum <"$1" | cut -c1-32))"
}

# quadforce on PATH, as the doc's commands call it; jobs inherit this environment (sbatch's
# default --export=ALL).
export PATH=$(dirname "$quadforce"):$PATH

# --- 3. the job array and its merge, then the unsharded sweep -----------------------------
stage_recipe() {
  local dir=$tmp/recipe
  log "recipe: docs/sweeps.md's job array ($recipe_shards shards of $recipe_samples samples, duration $recipe_duration) and its merge"
  cd "$dir"
  scaled_array "$recipe_shards" "$recipe_samples" "$recipe_duration" >sweep.sh
  sed 's/^/    /' sweep.sh
  # The doc's two submit lines as written; then the ids, to wait for them.
  printf '%s\necho "array job: ${jobid}"\n' "$doc_submit" >submit.sh
  local answer array_id merge_id
  answer=$(bash submit.sh) || fail "submitting (submit.sh from docs/sweeps.md) failed: $answer"
  printf '%s\n' "$answer" | sed 's/^/    /'
  array_id=$(sed -n 's/^array job: //p' <<<"$answer")
  merge_id=$(job_id_of "$(grep '^Submitted batch job' <<<"$answer")")
  [ -n "$array_id" ] && [ -n "$merge_id" ] || fail "no job ids in sbatch's answer: $answer"

  log "recipe: the unsharded sweep, run directly, meanwhile"
  local whole
  whole=$(unsharded_command "$(cat sweep.sh)" unsharded)
  echo "    $whole"
  run_child bash -c "$whole" || fail "the unsharded sweep failed: $whole"

  # The array first: if a task failed, the merge waits forever (DependencyNeverSatisfied).
  wait_job_done "$array_id" "$recipe_timeout"
  log "recipe: job states"
  expect_completed "$array_id"
  wait_job_done "$merge_id" "$recipe_timeout"
  expect_completed "$merge_id"
  log "recipe: the tasks' and the merge's outputs"
  local f tasks=0
  for f in slurm-"${array_id}"_*.out slurm-"${merge_id}".out; do
    sed "s|^|    $f: |" "$f"
  done
  # docs/sweeps.md: "Threads default to the CPUs SLURM gives the task".
  for f in slurm-"${array_id}"_*.out; do
    grep -q ' on 1 thread in ' "$f" || fail "$f: not 'on 1 thread' (--cpus-per-task=1)"
    tasks=$((tasks + 1))
  done
  [ "$tasks" -eq "$recipe_shards" ] || fail "$tasks outputs of array tasks, expected $recipe_shards"
  expect_same_file merged/results.csv unsharded/results.csv
  expect_same_file merged/sweep.yaml unsharded/sweep.yaml
}

# --- 4. preempted tasks, resumed -----------------------------------------------------------
# Relies on `quadforce sweep --resume`: the same command line plus --resume, after the process
# was stopped (SIGTERM or SIGKILL), continues from the finished rows, exits 0 when complete and
# writes the results.csv of an uninterrupted run. While a sweep runs its finished rows reach
# DIR/$journal (header first), so that is where a task's progress shows.
journal=results.partial.csv

# Stops task $2 of array job $1 once its shard shows rows: with `scancel` ($3 = cancel), as
# SLURM preempts or ends a job at its time limit (SIGTERM, then SIGKILL after KillWait); or
# ($3 = kill) with SIGKILL to its quadforce, as the OOM killer or a node that dies would.
preempt_task() {
  local array_id=$1 task=$2 how=$3
  local rows=shard-$task/$journal
  shows_progress() { [ -f "$rows" ] && [ "$(wc -l <"$rows")" -ge 2 ]; }
  wait_for "$preempt_timeout" "row in $rows (is --resume's journal named so?)" shows_progress
  local state
  state=$(squeue -h -j "${array_id}_${task}" -o %T 2>/dev/null)
  [ "$state" = RUNNING ] ||
    fail "preempt: task ${array_id}_${task} is '$state', not RUNNING, when its rows show: make the shards longer"
  local done_rows=$(($(wc -l <"$rows") - 1))
  if [ "$how" = cancel ]; then
    log "preempt: $done_rows rows in $rows; scancel ${array_id}_${task}"
    scancel "${array_id}_${task}"
    return
  fi
  # `scancel --signal=KILL` is a plain cancel (SIGTERM first), and `--batch --signal=KILL`
  # kills only the batch shell, leaving its quadforce running outside the job (proctrack/
  # linuxproc loses a process whose parent dies). So: the job's processes by scontrol listpids.
  local job pid pids=()
  job=$(squeue -h -j "${array_id}_${task}" -o %A)
  for pid in $(scontrol listpids "$job" 2>/dev/null | awk 'NR > 1 { print $1 }'); do
    [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = quadforce ] && pids+=("$pid")
  done
  [ ${#pids[@]} -eq 1 ] || fail "preempt: job $job (task ${array_id}_${task}) runs ${#pids[@]} quadforce processes (scontrol listpids), expected 1"
  log "preempt: $done_rows rows in $rows; kill -KILL ${pids[0]} (quadforce of job $job, task ${array_id}_${task})"
  kill -KILL "${pids[0]}"
}

stage_preempt() {
  local dir=$tmp/preempt
  log "preempt: the job array ($preempt_shards shards of $preempt_samples samples, duration $preempt_duration); both tasks will be stopped mid-run"
  cd "$dir"
  scaled_array "$preempt_shards" "$preempt_samples" "$preempt_duration" >sweep.sh
  local array_id
  array_id=$(job_id_of "$(sbatch --parsable sweep.sh)")
  [ -n "$array_id" ] || fail "no job id from sbatch --parsable sweep.sh"
  log "preempt: array job $array_id"
  # One after the other, so that this also works when only one task runs at a time.
  preempt_task "$array_id" 0 kill
  preempt_task "$array_id" 1 cancel
  wait_job_done "$array_id" "$preempt_timeout"
  log "preempt: job states after scancel"
  local states
  states=$(job_states "$array_id") || fail "scontrol show job $array_id failed"
  printf '%s\n' "$states" | sed 's/^/    /'
  if grep ' COMPLETED ' <<<"$states" >/dev/null; then
    fail "preempt: a task ended before scancel reached it: make the shards longer"
  fi
  grep -q " ${array_id}_0 FAILED exit 137:0 " <<<"$states" || fail "preempt: task ${array_id}_0 did not fail with exit 137 (its quadforce killed)"
  grep -q " ${array_id}_1 CANCELLED " <<<"$states" || fail "preempt: task ${array_id}_1 is not CANCELLED"
  for f in slurm-"${array_id}"_*.out; do sed "s|^|    $f: |" "$f"; done
  # The shards cut short are noticed: no merge yet.
  if quadforce sweep-merge shard-* --out merged-too-early >merge-too-early.out 2>&1; then
    fail "preempt: sweep-merge accepted the shards of the stopped tasks"
  fi
  log "preempt: sweep-merge refuses the cut shards: $(tail -n 1 merge-too-early.out)"

  # The same script, its command plus --resume, for the stopped tasks.
  sed '$ s/$/ --resume/' sweep.sh >resume.sh
  local resume_id merge_id
  resume_id=$(job_id_of "$(sbatch --parsable --array=0-$((preempt_shards - 1)) resume.sh)")
  [ -n "$resume_id" ] || fail "no job id from sbatch resume.sh"
  merge_id=$(job_id_of "$(sbatch --parsable --dependency=afterok:"$resume_id" \
    --wrap 'quadforce sweep-merge shard-* --out merged')")
  [ -n "$merge_id" ] || fail "no job id for the merge"
  log "preempt: resubmitted as array job $resume_id (sbatch --array=0-$((preempt_shards - 1)) resume.sh), merge job $merge_id"
  sed 's/^/    /' resume.sh | tail -n 3

  log "preempt: the unsharded sweep, run directly, meanwhile"
  local whole
  whole=$(unsharded_command "$(cat sweep.sh)" unsharded)
  run_child bash -c "$whole" || fail "the unsharded sweep failed: $whole"

  wait_job_done "$resume_id" "$preempt_timeout"
  log "preempt: job states"
  expect_completed "$resume_id"
  wait_job_done "$merge_id" "$preempt_timeout"
  expect_completed "$merge_id"
  for f in slurm-"${resume_id}"_*.out slurm-"${merge_id}".out; do sed "s|^|    $f: |" "$f"; done
  expect_same_file merged/results.csv unsharded/results.csv
  expect_same_file merged/sweep.yaml unsharded/sweep.yaml
}

for s in ${stages//,/ }; do
  "stage_$s"
done
log "job completions (jobcomp.log)"
sed -E 's/^JobId=([0-9]+) .*Name=([^ ]*) JobState=([A-Z_]+) .*ExitCode=([0-9:]+).*/    \1 \2 \3 \4/' "$tmp/log/jobcomp.log" 2>/dev/null || true
