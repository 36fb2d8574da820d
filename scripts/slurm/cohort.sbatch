#!/usr/bin/env bash
#SBATCH --job-name=myofatigue-cohort
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#
# cohort.sbatch — one shard of a myofatigue cohort, as a Slurm job-array task.
#
# Each array task runs
#   $MYOFATIGUE cohort run "$PLAN" --out "$OUT/shard-$K" --shard $K/$N \
#       --resume --threads ${SLURM_CPUS_PER_TASK:-1}
# with K = (SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN) / STEP + 1  (1-based)
#      N = SLURM_ARRAY_TASK_COUNT
# so `--array=0-9`, `--array=1-10` and `--array=0-18:2` all give K = 1..10, N = 10.
# Throttles (`--array=1-100%8`) are fine. Index lists with gaps (`--array=1,5,7`)
# are refused because K would not be 1..N.
#
# Inputs (environment; sbatch passes the submitting shell's environment by default):
#   MYOFATIGUE  path to the binary                  default: `myofatigue` on PATH
#   PLAN        the cohort plan (.toml)             required
#   OUT         results folder; shard K goes to $OUT/shard-K (created if missing)
#                                                   required
# --cpus-per-task sets --threads (defaults to 1).
# --resume makes a requeued or resubmitted task skip runs already in
# $OUT/shard-K/runs/, so a failed array can simply be submitted again.
#
# Usually submitted by submit.sh, which also queues merge.sbatch behind it.
# By hand:
#   PLAN=plan.toml OUT=/scratch/cohort sbatch --array=1-10 --cpus-per-task=4 \
#       --output=/scratch/cohort/logs/cohort-%A_%a.out scripts/slurm/cohort.sbatch
set -euo pipefail

die() { printf 'cohort.sbatch: ERROR: %s\n' "$*" >&2; exit 2; }

MYOFATIGUE=${MYOFATIGUE:-myofatigue}
[[ -n ${PLAN:-} ]] || die "PLAN is not set (export PLAN=/path/to/plan.toml)"
[[ -n ${OUT:-}  ]] || die "OUT is not set (export OUT=/path/to/results)"
[[ -f $PLAN && -r $PLAN ]] || die "PLAN '$PLAN' is not a readable file"

if [[ -z ${SLURM_ARRAY_TASK_ID:-} || -z ${SLURM_ARRAY_TASK_MIN:-} || -z ${SLURM_ARRAY_TASK_COUNT:-} ]]; then
    die "not running as a Slurm array task (SLURM_ARRAY_TASK_ID/MIN/COUNT unset); submit with sbatch --array=1-N"
fi
id=$SLURM_ARRAY_TASK_ID
min=$SLURM_ARRAY_TASK_MIN
N=$SLURM_ARRAY_TASK_COUNT
step=${SLURM_ARRAY_TASK_STEP:-1}
for v in "$id" "$min" "$N" "$step"; do
    [[ $v =~ ^[0-9]+$ ]] || die "unexpected Slurm array variables: ID=$id MIN=$min COUNT=$N STEP=$step"
done
(( step > 0 && (id - min) % step == 0 )) || die "array index $id is not on the MIN=$min STEP=$step grid"
K=$(( (id - min) / step + 1 ))
(( N >= 1 && K >= 1 && K <= N )) || die "array index $id gives shard $K of $N; use a contiguous range such as --array=1-$N"

command -v "$MYOFATIGUE" >/dev/null 2>&1 || die "binary '$MYOFATIGUE' not found (set MYOFATIGUE=/path/to/myofatigue)"

threads=${SLURM_CPUS_PER_TASK:-1}
shard_dir="$OUT/shard-$K"
mkdir -p "$shard_dir"

cmd=("$MYOFATIGUE" cohort run "$PLAN" --out "$shard_dir" --shard "$K/$N" --resume --threads "$threads")
printf 'cohort.sbatch: job %s_%s on %s: shard %s/%s, %s thread(s)\n' \
    "${SLURM_ARRAY_JOB_ID:-?}" "$id" "$(hostname -s)" "$K" "$N" "$threads"
printf 'cohort.sbatch: +'; printf ' %q' "${cmd[@]}"; printf '\n'
start=$SECONDS
"${cmd[@]}"
printf 'cohort.sbatch: shard %s/%s done in %ss -> %s\n' "$K" "$N" "$(( SECONDS - start ))" "$shard_dir"
