#!/usr/bin/env bash
# Long fuzzing campaign over every parser (the targets of tests/fuzz_parsers.rs):
# model TOML, MJCF, OpenSim, C3D, EMG text, boundary-condition CSV, session JSON.
#
#   scripts/fuzz.sh [SECONDS] [TARGET...]
#
# SECONDS (default 600) is the whole campaign, split evenly over the targets
# (all seven, or the ones named: model_toml mjcf osim c3d emg_text bc_csv
# session). Each target runs in its own test process, one after the other
# (a hang or an oversized allocation ends only its own), with a seed from
# the clock (FUZZ_SEED to repeat one). Findings (minimized inputs
# with a .txt naming the panic) go to FUZZ_OUT (default
# target/fuzz-findings/<date>); copy the ones worth keeping to
# fuzz/crashes/<target>/ and, while unfixed, list them in
# fuzz/known_crashes.txt. The summary lines ("fuzz <target>: N executions")
# are also in $FUZZ_OUT/log.txt. Other FUZZ_* variables are documented at
# the top of tests/fuzz_parsers.rs.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds="${1:-600}"
shift || true
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
    targets=(model_toml mjcf osim c3d emg_text bc_csv session)
fi
case "$seconds" in
    '' | *[!0-9]*) echo "SECONDS must be a whole number, got '$seconds'" >&2; exit 2 ;;
esac
per_target=$((seconds / ${#targets[@]}))
[ "$per_target" -ge 1 ] || per_target=1

target_dir="${CARGO_TARGET_DIR:-target}"
export FUZZ_SECONDS="$per_target"
export FUZZ_SEED="${FUZZ_SEED:-$(date +%s)}"
export FUZZ_OUT="${FUZZ_OUT:-$target_dir/fuzz-findings/$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$FUZZ_OUT"
FUZZ_OUT="$(cd "$FUZZ_OUT" && pwd)"
export FUZZ_OUT

echo "fuzz: ${#targets[@]} target(s), ${per_target} s each, seed $FUZZ_SEED, findings in $FUZZ_OUT"
cargo test --release --test fuzz_parsers --no-run
status=0
: >"$FUZZ_OUT/log.txt"
for t in "${targets[@]}"; do
    # --exact keeps `fuzz_c3d` from matching other tests.
    cargo test --release --test fuzz_parsers -- --exact --nocapture "fuzz_$t" 2>&1 |
        tee -a "$FUZZ_OUT/log.txt" || status=1
done
echo
echo "fuzz: summary (seed $FUZZ_SEED)"
grep -E '^fuzz [a-z_0-9]+: ([0-9]+ executions|panic|slow|PANIC|HANG|saved)' "$FUZZ_OUT/log.txt" || true
grep -E 'HANG|allocation above' "$FUZZ_OUT/log.txt" || true
exit "$status"
