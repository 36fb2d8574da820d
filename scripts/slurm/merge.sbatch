#!/usr/bin/env bash
#SBATCH --job-name=myofatigue-merge
#SBATCH --cpus-per-task=1
#SBATCH --ntasks=1
#
# merge.sbatch — join the shard folders of a cohort into one parquet file:
#   $MYOFATIGUE cohort merge $OUT/shard-1 $OUT/shard-2 ... --out $OUT/cohort.parquet
# Shards are passed in numeric order (shard-2 before shard-10).
#
# Inputs (environment):
#   MYOFATIGUE  path to the binary                  default: `myofatigue` on PATH
#   OUT         results folder holding shard-*/     required
#   SHARDS      expected number of shards           optional; when set, the merge
#               refuses to run unless exactly shard-1..shard-$SHARDS are present
# Every shard folder must hold cohort.parquet, which `cohort run` writes only
# when its shard is complete.
#
# submit.sh queues this with --dependency=afterok:<array job>, so it starts only
# after every array task succeeded.
set -euo pipefail

die() { printf 'merge.sbatch: ERROR: %s\n' "$*" >&2; exit 2; }

MYOFATIGUE=${MYOFATIGUE:-myofatigue}
[[ -n ${OUT:-} ]] || die "OUT is not set (export OUT=/path/to/results)"
[[ -d $OUT ]] || die "OUT '$OUT' is not a directory"
command -v "$MYOFATIGUE" >/dev/null 2>&1 || die "binary '$MYOFATIGUE' not found (set MYOFATIGUE=/path/to/myofatigue)"

# Collect (number, folder) pairs and sort by number: a glob would put shard-10
# before shard-2.
pairs=()
for d in "$OUT"/shard-*; do
    [[ -d $d ]] || continue
    n=${d##*/shard-}
    [[ $n =~ ^[0-9]+$ ]] || { printf 'merge.sbatch: skipping %s (not shard-<number>)\n' "$d" >&2; continue; }
    pairs+=("$((10#$n))"$'\t'"$d")
done
((${#pairs[@]})) || die "no shard-<number> folders in '$OUT'"
mapfile -t pairs < <(printf '%s\n' "${pairs[@]}" | sort -t $'\t' -k1,1n)

nums=() shards=()
for p in "${pairs[@]}"; do
    nums+=("${p%%$'\t'*}")
    shards+=("${p#*$'\t'}")
done

if [[ -n ${SHARDS:-} ]]; then
    [[ $SHARDS =~ ^[1-9][0-9]*$ ]] || die "SHARDS='$SHARDS' is not a positive integer"
    expected=$(seq 1 "$SHARDS" | tr '\n' ' ')
    got=$(printf '%s ' "${nums[@]}")
    [[ $got == "$expected" ]] || die "expected shards 1..$SHARDS, found: $got"
fi

for d in "${shards[@]}"; do
    [[ -f $d/cohort.parquet ]] || die "$d has no cohort.parquet: that shard did not finish"
done

cmd=("$MYOFATIGUE" cohort merge "${shards[@]}" --out "$OUT/cohort.parquet")
printf 'merge.sbatch: job %s on %s: merging %d shard(s)\n' "${SLURM_JOB_ID:-?}" "$(hostname -s)" "${#shards[@]}"
printf 'merge.sbatch: +'; printf ' %q' "${cmd[@]}"; printf '\n'
"${cmd[@]}"
printf 'merge.sbatch: wrote %s (%s bytes)\n' "$OUT/cohort.parquet" "$(stat -c %s "$OUT/cohort.parquet")"
