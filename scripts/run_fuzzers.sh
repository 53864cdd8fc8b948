#!/usr/bin/env bash
# Runs each libFuzzer target of FUZZ_DIR for SECONDS, JOBS of them at a time (each fuzzer is one process on
# one core), from the committed seed corpora; new inputs go to FUZZ_DIR/corpus. Every target runs to its
# end; each one's statistics are printed, and each failure with the tail of its log.
#   scripts/run_fuzzers.sh FUZZ_DIR SECONDS JOBS TARGET...
set -uo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
fuzz_dir=$1 seconds=$2 jobs=$3
shift 3
run_one() {
  local target=$1
  mkdir -p "$fuzz_dir/corpus/$target"
  "$fuzz_dir/tests/fuzz/fuzz_$target" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$fuzz_dir/" \
    "$fuzz_dir/corpus/$target" "tests/fuzz/corpus/$target" 2> "$fuzz_dir/fuzz_$target.log"
  echo $? > "$fuzz_dir/fuzz_$target.status"
}
export -f run_one
export fuzz_dir seconds
printf '%s\n' "$@" | xargs -P "$jobs" -I{} bash -c 'run_one {}'
failed=0
for target in "$@"; do
  echo "fuzz_$target: $seconds s"
  if [[ "$(cat "$fuzz_dir/fuzz_$target.status" 2>/dev/null)" == 0 ]]; then
    grep -E 'stat::number_of_executed_units|stat::peak_rss_mb' "$fuzz_dir/fuzz_$target.log"
  else
    echo "fuzz_$target FAILED:"
    tail -40 "$fuzz_dir/fuzz_$target.log"
    failed=1
  fi
done
exit $failed
