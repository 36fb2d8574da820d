#!/usr/bin/env bash
# prove_local.sh PLAN BIN WORKDIR N
#
# End-to-end proof that the Slurm scripts reproduce an unsharded cohort run:
#   1. local_cluster.sh brings up a one-node Slurm cluster on this host (root),
#   2. BIN cohort run PLAN --out WORKDIR/single           (no Slurm, no shards)
#   3. submit.sh PLAN WORKDIR/array N with MYOFATIGUE=BIN  (array of N + merge)
#   4. waits for both jobs (polling `scontrol show job`; no accounting needed),
#      prints every array task's state and the merge job's log,
#   5. cmp each of WORKDIR/single/cohort{,.muscles,.regions}.parquet with WORKDIR/array/'s.
# Ends with a line "PASS: ..." (exit 0) or "FAIL: ..." (exit 1).
#
# WORKDIR/single, WORKDIR/array and WORKDIR/logs are deleted first, so that
# --resume cannot pick up an earlier attempt. Job output goes to WORKDIR/logs.
#
# Environment: TIMEOUT_S (default 3600) bounds the wait for the jobs.
set -euo pipefail

(($# == 4)) || { echo "usage: $0 PLAN BIN WORKDIR N" >&2; exit 2; }
PLAN=$1 BIN=$2 WORKDIR=$3 N=$4
TIMEOUT_S=${TIMEOUT_S:-3600}
here=$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)

fail() { printf 'FAIL: %s\n' "$*"; exit 1; }
[[ -f $PLAN ]] || fail "plan '$PLAN' not found"
[[ -x $BIN ]]  || fail "binary '$BIN' is not executable"
[[ $N =~ ^[1-9][0-9]*$ ]] || fail "N='$N' must be a positive integer"
PLAN=$(realpath -- "$PLAN")
BIN=$(realpath -- "$BIN")
mkdir -p -- "$WORKDIR"
WORKDIR=$(realpath -- "$WORKDIR")
rm -rf -- "$WORKDIR/single" "$WORKDIR/array" "$WORKDIR/logs"
mkdir -p -- "$WORKDIR/logs"

echo "== 1. local Slurm cluster"
"$here/local_cluster.sh"

echo "== 2. unsharded run: $BIN cohort run $PLAN --out $WORKDIR/single"
t0=$SECONDS
"$BIN" cohort run "$PLAN" --out "$WORKDIR/single"
echo "   done in $((SECONDS - t0))s"

echo "== 3. submit $N shard(s)"
ids=$(MYOFATIGUE=$BIN LOGDIR=$WORKDIR/logs "$here/submit.sh" "$PLAN" "$WORKDIR/array" "$N")
echo "$ids"
array_job=$(sed -n 's/^array_job=//p' <<<"$ids")
merge_job=$(sed -n 's/^merge_job=//p' <<<"$ids")
[[ -n $array_job && -n $merge_job ]] || fail "could not read job ids from submit.sh"

# One line per job (per array task once they are split): "JobId TaskId State Reason ExitCode".
job_lines() {
    { scontrol show job -o "$1" 2>/dev/null || true; } | awk '{
        id = "-"; task = "-"; st = "?"; rs = "-"; ec = "-"
        for (i = 1; i <= NF; i++) {
            split($i, kv, "=")
            if (kv[1] == "JobId") id = kv[2]
            else if (kv[1] == "ArrayTaskId") task = kv[2]
            else if (kv[1] == "JobState") st = kv[2]
            else if (kv[1] == "Reason") rs = kv[2]
            else if (kv[1] == "ExitCode") ec = kv[2]
        }
        print id, task, st, rs, ec
    }'
}
# 0 when every line is in a final state. A job slurmctld no longer knows has
# ended too, and so has one that can never start (DependencyNeverSatisfied).
all_ended() {
    local lines
    lines=$(job_lines "$1")
    [[ -z $lines ]] && return 0
    awk '$3 !~ /^(COMPLETED|FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|PREEMPTED|BOOT_FAIL|DEADLINE|REVOKED)$/ &&
         $4 != "DependencyNeverSatisfied" { busy = 1 } END { exit busy }' <<<"$lines"
}

echo "== 4. waiting for array job $array_job and merge job $merge_job (timeout ${TIMEOUT_S}s)"
t0=$SECONDS
last=""
until all_ended "$array_job" && all_ended "$merge_job"; do
    now=$(job_lines "$array_job" | awk '{print $3}' | sort | uniq -c | tr -s ' \n' ' ')
    now="array:${now} merge: $(job_lines "$merge_job" | awk '{print $3}')"
    if [[ $now != "$last" ]]; then printf '   [%4ss] %s\n' "$((SECONDS - t0))" "$now"; last=$now; fi
    ((SECONDS - t0 < TIMEOUT_S)) || { scancel "$array_job" "$merge_job" || true; fail "jobs still running after ${TIMEOUT_S}s (cancelled)"; }
    sleep 2
done
echo "   both ended after $((SECONDS - t0))s"

echo "== array task states (JobId ArrayTaskId JobState Reason ExitCode)"
array_states=$(job_lines "$array_job" | sort -k2,2n)
while IFS= read -r line; do printf '   %s\n' "$line"; done <<<"$array_states"
bad_tasks=$(awk '$3 != "COMPLETED"' <<<"$array_states")
# Last lines of each task's log (whole log for a task that did not complete).
while read -r _ task state _; do
    f="$WORKDIR/logs/cohort-${array_job}_${task}.out"
    [[ -f $f ]] || continue
    echo "== log of task $task ($state): $f"
    if [[ $state == COMPLETED ]]; then tail -n 5 -- "$f"; else cat -- "$f"; fi | sed 's/^/   /'
done <<<"$array_states"

echo "== merge job state"
merge_state=$(job_lines "$merge_job")
echo "   $merge_state"
merge_log="$WORKDIR/logs/merge-$merge_job.out"
echo "== merge job log ($merge_log)"
if [[ -f $merge_log ]]; then sed 's/^/   /' "$merge_log"; else echo "   (none: the merge job never ran)"; fi

echo "== 5. compare"
[[ -z $bad_tasks ]] || fail "array tasks did not all complete"
[[ $(awk '{print $3}' <<<"$merge_state") == COMPLETED ]] || fail "merge job $merge_job did not complete: $merge_state"
# The runs table and its two side tables (muscles, regions).
for table in cohort cohort.muscles cohort.regions; do
    single="$WORKDIR/single/$table.parquet"
    merged="$WORKDIR/array/$table.parquet"
    [[ -f $single ]] || fail "$single missing"
    [[ -f $merged ]] || fail "$merged missing"
    stat -c '   %s bytes  %n' -- "$single" "$merged"
    cmp -- "$single" "$merged" || fail "$merged differs from $single"
done
printf 'PASS: %s shard(s) via Slurm merged byte-identical to the unsharded run (runs, muscles and regions tables)\n' "$N"
