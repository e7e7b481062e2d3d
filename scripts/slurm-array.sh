#!/bin/bash
# A uavgeo campaign as a Slurm job array (SPEC §17): one array task per shard,
# `uavgeo campaign CONFIG --shard I/N`, then a merge job that starts once every
# task has succeeded (--dependency=afterok) and joins the shards with
# `uavgeo merge` into the file one run of all the trials would have written.
# Trial n depends only on (seed, n), so the shards need no communication.
#
# Usage:
#   scripts/slurm-array.sh [--settings FILE] submit      sbatch the array, then the dependent merge job
#   scripts/slurm-array.sh [--settings FILE] task [T]    run array task T (default: $SLURM_ARRAY_TASK_ID)
#   scripts/slurm-array.sh [--settings FILE] merge       merge every point's shards, then run AFTER_MERGE
#   scripts/slurm-array.sh [--settings FILE] print-task T | print-merge | print-submit
#                                                        the commands those would run, one per line
#   scripts/slurm-array.sh [--settings FILE] tasks       the number of array tasks
# The print modes and `task`/`merge` run without a scheduler: run every task,
# then merge, and the result is what the cluster would make.
#
# Variables, from the environment or the --settings file (a bash file it
# sources; `uavgeo study --slurm` writes one):
#   UAVGEO         the uavgeo executable (default: uavgeo on the PATH)
#   CONFIG         the mission config; or POINTS, a file of "NAME<tab>CONFIG"
#                  lines, one campaign per line (a study's points)
#   NAME           the output name of CONFIG (default: its file name without .yaml)
#   OVERRIDES      --set key=value pairs for CONFIG, separated by spaces
#   TRIALS         trials T of each campaign (required)
#   SHARDS         shards N per campaign, 1 <= N <= T (default 4); task T runs
#                  shard T % N of point T / N: trials floor(I*T/N) to floor((I+1)*T/N)-1
#   SEED           the campaign seed (default 1)
#   STORE          full or summary (default full)
#   OUT_DIR        where NAME.h5 goes; the shards go to OUT_DIR/shards (default: .)
#   THREADS        OpenMP threads per task (default: $SLURM_CPUS_PER_TASK in a task,
#                  else CPUS_PER_TASK, so that print-task shows what a task will run)
#   CPUS_PER_TASK  what `submit` asks Slurm for per task (default 1)
#   MEM            memory per task, sbatch --mem (e.g. 4G; default: the cluster's)
#   LOG_DIR        where the jobs' logs go, one per task: LOG_DIR/uavgeo-shards-JOB_TASK.out
#                  and .err, LOG_DIR/uavgeo-merge-JOB.out and .err (default: sbatch's,
#                  slurm-JOB_TASK.out in the submit directory)
#   MAX_ARRAY_SIZE the cluster's MaxArraySize (scontrol show config), which bounds
#                  an array's indices; more tasks are submitted as several arrays
#                  of at most that many, the merge after all of them (default 1001,
#                  Slurm's default)
#   THROTTLE       at most this many tasks of an array running at once (--array=...%THROTTLE)
#   SBATCH_ARGS    more sbatch options for both jobs, e.g. "--partition=short --time=2:00:00"
#   AFTER_MERGE    a bash array: a command the merge job runs last (a study's report)
# A task runs its shard with --resume, so a task that Slurm requeues (or that
# is submitted again) continues its shard instead of starting over; `merge`
# refuses to replace an existing NAME.h5 unless FORCE_MERGE=1.
set -euo pipefail

script=$(readlink -f "${BASH_SOURCE[0]}")
settings=""
if [[ ${1:-} == --settings ]]; then
  settings=$(readlink -f "${2:?--settings needs a file}")
  # shellcheck source=/dev/null
  source "$settings"
  shift 2
fi
mode=${1:-task}
UAVGEO=${UAVGEO:-uavgeo}
SHARDS=${SHARDS:-4}
SEED=${SEED:-1}
STORE=${STORE:-full}
OUT_DIR=${OUT_DIR:-.}
CPUS_PER_TASK=${CPUS_PER_TASK:-1}
THREADS=${THREADS:-${SLURM_CPUS_PER_TASK:-$CPUS_PER_TASK}}
MAX_ARRAY_SIZE=${MAX_ARRAY_SIZE:-1001}

fail() {
  echo "slurm-array.sh: error: $*" >&2
  exit 2
}
[[ -n ${TRIALS:-} ]] || fail "TRIALS is not set"
whole() { [[ $2 =~ ^[1-9][0-9]*$ ]] || fail "$1 must be a whole number >= 1, got '$2'"; }
whole SHARDS "$SHARDS"
whole CPUS_PER_TASK "$CPUS_PER_TASK"
whole THREADS "$THREADS"
whole MAX_ARRAY_SIZE "$MAX_ARRAY_SIZE"
[[ -z ${THROTTLE:-} ]] || whole THROTTLE "$THROTTLE"

# The campaigns, one "NAME<tab>CONFIG" line each.
points() {
  if [[ -n ${POINTS:-} ]]; then
    grep -v '^[[:space:]]*$' "$POINTS"
  else
    [[ -n ${CONFIG:-} ]] || fail "set CONFIG (one campaign) or POINTS (a file of NAME<tab>CONFIG lines)"
    printf '%s\t%s\n' "${NAME:-$(basename "$CONFIG" .yaml)}" "$CONFIG"
  fi
}
point_count() { points | wc -l; }
shard_file() { echo "$OUT_DIR/shards/$1.shard-$2-of-$SHARDS.h5"; }

# Runs, or with print=1 prints, one command.
print=0
run() {
  if ((print)); then
    printf '%q ' "$@" | sed 's/ $//'
    echo
  else
    "$@"
  fi
}

task() {
  local t=${1:-${SLURM_ARRAY_TASK_ID:-}}
  [[ $t =~ ^[0-9]+$ ]] || fail "task needs an array index (or SLURM_ARRAY_TASK_ID)"
  # The arrays after the first of a split submission (MAX_ARRAY_SIZE) count from their offset.
  [[ -z ${1:-} ]] && t=$((t + ${TASK_OFFSET:-0}))
  local count
  count=$(point_count)
  ((t < count * SHARDS)) || fail "task $t: the array has $((count * SHARDS)) tasks (0 to $((count * SHARDS - 1)))"
  local name config
  IFS=$'\t' read -r name config < <(points | sed -n "$((t / SHARDS + 1))p")
  local sets=()
  if [[ -z ${POINTS:-} ]]; then
    for pair in ${OVERRIDES:-}; do sets+=(--set "$pair"); done
  fi
  ((print)) || mkdir -p "$OUT_DIR/shards"
  run "$UAVGEO" campaign "$config" "${sets[@]}" --trials "$TRIALS" --seed "$SEED" --store "$STORE" \
    --shard "$((t % SHARDS))/$SHARDS" --out "$(shard_file "$name" $((t % SHARDS)))" --threads "$THREADS" --resume
}

merge() {
  local name config force=()
  [[ ${FORCE_MERGE:-0} == 1 ]] && force=(--force)
  while IFS=$'\t' read -r name config; do
    local shards=()
    for ((i = 0; i < SHARDS; ++i)); do shards+=("$(shard_file "$name" "$i")"); done
    run "$UAVGEO" merge "$OUT_DIR/$name.h5" "${shards[@]}" "${force[@]}"
  done < <(points)
  if [[ -n ${AFTER_MERGE+x} ]]; then run "${AFTER_MERGE[@]}"; fi
}

# The array job (several, of at most MAX_ARRAY_SIZE tasks each, where the
# cluster's limit needs it), then the merge job once every task has succeeded.
submit() {
  local tasks again=("$script")
  tasks=$(($(point_count) * SHARDS))
  [[ -n $settings ]] && again+=(--settings "$settings")
  if ((!print)) && ! command -v sbatch >/dev/null; then
    fail "submit needs Slurm's sbatch, which is not on the PATH;" \
      "without a scheduler run 'task I' for each of the $tasks tasks, then 'merge'"
  fi
  local common=(--export=ALL) extra logs_task=() logs_merge=()
  read -r -a extra <<<"${SBATCH_ARGS:-}"
  common+=("${extra[@]}")
  [[ -n ${MEM:-} ]] && common+=(--mem="$MEM")
  if [[ -n ${LOG_DIR:-} ]]; then
    ((print)) || mkdir -p "$LOG_DIR"
    logs_task=(--output="$LOG_DIR/%x-%A_%a.out" --error="$LOG_DIR/%x-%A_%a.err")
    logs_merge=(--output="$LOG_DIR/%x-%j.out" --error="$LOG_DIR/%x-%j.err")
  fi
  local wrap_merge jobs=() arrays=0
  wrap_merge=$(printf '%q ' "${again[@]}" merge)
  for ((offset = 0; offset < tasks; offset += MAX_ARRAY_SIZE)); do
    local size=$((tasks - offset < MAX_ARRAY_SIZE ? tasks - offset : MAX_ARRAY_SIZE))
    local wrap_task
    wrap_task=$(printf '%q ' "${again[@]}" task)
    ((offset > 0)) && wrap_task="TASK_OFFSET=$offset $wrap_task"
    local job
    job=$(run sbatch --parsable "${common[@]}" "${logs_task[@]}" --job-name=uavgeo-shards \
      --array="0-$((size - 1))${THROTTLE:+%$THROTTLE}" --cpus-per-task="$CPUS_PER_TASK" --wrap="$wrap_task")
    if ((print)); then
      echo "$job"
      job=JOB$((arrays + 1))  # what the merge's dependency names
    fi
    jobs+=("${job%%;*}")  # --parsable prints "JOB" or "JOB;CLUSTER"
    arrays=$((arrays + 1))
  done
  local after merge_job
  after=$(IFS=:; echo "${jobs[*]}")
  merge_job=$(run sbatch --parsable "${common[@]}" "${logs_merge[@]}" --job-name=uavgeo-merge \
    --dependency="afterok:$after" --wrap="$wrap_merge")
  if ((print)); then
    echo "$merge_job"
    return
  fi
  if ((arrays == 1)); then
    echo "submitted array job ${jobs[0]} ($tasks tasks) and merge job ${merge_job%%;*}"
  else
    echo "submitted $arrays array jobs ${jobs[*]} ($tasks tasks, at most $MAX_ARRAY_SIZE each)" \
      "and merge job ${merge_job%%;*}"
  fi
}

case $mode in
  task) task "${2:-}" ;;
  merge) merge ;;
  submit) submit ;;
  tasks) point_count | awk -v n="$SHARDS" '{ print $1 * n }' ;;
  print-task) print=1 task "${2:-}" ;;
  print-merge) print=1 merge ;;
  print-submit) print=1 submit ;;
  *) fail "unknown mode '$mode' (submit, task, merge, print-task, print-merge, print-submit, tasks)" ;;
esac
