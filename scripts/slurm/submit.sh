#!/usr/bin/env bash
# submit.sh PLAN OUT N [extra sbatch args...]
#
# Queues a myofatigue cohort on Slurm:
#   1. cohort.sbatch as a job array --array=1-N (shard K of N -> OUT/shard-K),
#   2. merge.sbatch with --dependency=afterok:<array job>, which writes
#      OUT/cohort.parquet once every array task has succeeded.
# If any array task fails, the merge job is cancelled (--kill-on-invalid-dep=yes)
# instead of pending forever; fix the cause and run submit.sh again: --resume
# lets the shards skip the runs they already finished.
#
# Extra arguments go to both sbatch calls, e.g. -p long -A myproj --time=4:00:00
# --cpus-per-task=8 (the array's --threads follows --cpus-per-task).
#
# Environment:
#   MYOFATIGUE  binary to run; default `myofatigue` on PATH. A path is made
#               absolute, a bare name is looked up on PATH here, so the jobs
#               run the same binary as long as the file system is shared.
#   LOGDIR      where job output files go; default OUT/logs
#               (cohort-<arrayjob>_<task>.out, merge-<job>.out)
# PLAN, OUT and LOGDIR must be on a file system every compute node sees.
#
# Prints the two job ids on stdout, one per line, as
#   array_job=<id>
#   merge_job=<id>
set -euo pipefail

usage() { echo "usage: $0 PLAN OUT N [extra sbatch args...]" >&2; exit 2; }
die() { printf 'submit.sh: ERROR: %s\n' "$*" >&2; exit 2; }

(($# >= 3)) || usage
PLAN=$1 OUT=$2 N=$3
shift 3
extra=("$@")

[[ -f $PLAN && -r $PLAN ]] || die "PLAN '$PLAN' is not a readable file"
[[ $N =~ ^[1-9][0-9]*$ ]] || die "N='$N' must be a positive integer"
command -v sbatch >/dev/null 2>&1 || die "sbatch not found: is this a Slurm login node?"

MYOFATIGUE=${MYOFATIGUE:-myofatigue}
if [[ $MYOFATIGUE == */* ]]; then
    MYOFATIGUE=$(realpath -- "$MYOFATIGUE")
else
    resolved=$(command -v -- "$MYOFATIGUE") || die "binary '$MYOFATIGUE' not found on PATH (set MYOFATIGUE=/path/to/myofatigue)"
    MYOFATIGUE=$resolved
fi
[[ -x $MYOFATIGUE ]] || die "MYOFATIGUE '$MYOFATIGUE' is not executable"

PLAN=$(realpath -- "$PLAN")
mkdir -p -- "$OUT"
OUT=$(realpath -- "$OUT")
LOGDIR=${LOGDIR:-$OUT/logs}
mkdir -p -- "$LOGDIR"      # Slurm does not create the --output folder
LOGDIR=$(realpath -- "$LOGDIR")
SHARDS=$N
export MYOFATIGUE PLAN OUT SHARDS

here=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)

array_out=$(sbatch --parsable --export=ALL \
    --array="1-$N" \
    --output="$LOGDIR/cohort-%A_%a.out" \
    "${extra[@]}" \
    "$here/cohort.sbatch")
array_job=${array_out%%;*}          # --parsable prints "id" or "id;cluster"
[[ $array_job =~ ^[0-9]+$ ]] || die "could not read the array job id from sbatch: '$array_out'"

if ! merge_out=$(sbatch --parsable --export=ALL \
    --dependency="afterok:$array_job" --kill-on-invalid-dep=yes \
    --output="$LOGDIR/merge-%j.out" \
    "${extra[@]}" \
    "$here/merge.sbatch"); then
    scancel "$array_job" || true
    die "merge submission failed; cancelled array job $array_job"
fi
merge_job=${merge_out%%;*}

printf 'submit.sh: %s shard(s) of %s -> %s (logs in %s)\n' "$N" "$PLAN" "$OUT" "$LOGDIR" >&2
echo "array_job=$array_job"
echo "merge_job=$merge_job"
