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
#   THREADS        OpenMP threads per task (default: $SLURM_CPUS_PER_TASK, else 1)
#   CPUS_PER_TASK  what `submit` asks Slurm for per task (default 1)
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
THREADS=${THREADS:-${SLURM_CPUS_PER_TASK:-1}}
CPUS_PER_TASK=${CPUS_PER_TASK:-1}

fail() {
  echo "slurm-array.sh: error: $*" >&2
  exit 2
}
[[ -n ${TRIALS:-} ]] || fail "TRIALS is not set"
[[ $SHARDS =~ ^[1-9][0-9]*$ ]] || fail "SHARDS must be a whole number >= 1, got '$SHARDS'"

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

# The array job, then the merge job once every task has succeeded.
submit() {
  local tasks again=("$script")
  tasks=$(($(point_count) * SHARDS))
  [[ -n $settings ]] && again+=(--settings "$settings")
  local wrap_task wrap_merge
  wrap_task=$(printf '%q ' "${again[@]}" task)
  wrap_merge=$(printf '%q ' "${again[@]}" merge)
  local common=(--export=ALL) extra
  read -r -a extra <<<"${SBATCH_ARGS:-}"
  common+=("${extra[@]}")
  if ((print)); then
    run sbatch --parsable "${common[@]}" --job-name=uavgeo-shards --array="0-$((tasks - 1))" \
      --cpus-per-task="$CPUS_PER_TASK" --wrap="$wrap_task"
    run sbatch --parsable "${common[@]}" --job-name=uavgeo-merge --dependency=afterok:JOB --wrap="$wrap_merge"
    return
  fi
  local job
  job=$(sbatch --parsable "${common[@]}" --job-name=uavgeo-shards --array="0-$((tasks - 1))" \
    --cpus-per-task="$CPUS_PER_TASK" --wrap="$wrap_task")
  job=${job%%;*}  # --parsable prints "JOB" or "JOB;CLUSTER"
  local merge_job
  merge_job=$(sbatch --parsable "${common[@]}" --job-name=uavgeo-merge --dependency="afterok:$job" --wrap="$wrap_merge")
  echo "submitted array job $job ($tasks tasks) and merge job ${merge_job%%;*}"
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
