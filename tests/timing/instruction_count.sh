#!/usr/bin/env bash
# Counts the instructions infer executes (callgrind, inside run_once only) for several kinds of input
# and fails unless every count is identical: the time of infer does not depend on the data.
# HALLUCINATE_KINDS: the input kinds (instruction_count.cpp's value_of; front_end adds near and far).
set -euo pipefail
binary=$1 weights=$2 work=$3 head=${4:-point}
command -v valgrind > /dev/null || { echo "valgrind not installed: cannot check instruction counts"; exit 1; }
mkdir -p "$work"
kinds=(${HALLUCINATE_KINDS:-walls zeros ones nan inf denormal huge})
[ ${#kinds[@]} -ge 2 ] || { echo "HALLUCINATE_KINDS must name at least two input kinds to compare"; exit 1; }
first=""
for kind in "${kinds[@]}"; do
  out="$work/callgrind.$kind"
  valgrind --tool=callgrind --toggle-collect='run_once*' --callgrind-out-file="$out" "$binary" "$weights" "$kind" "$head" \
    > "$work/$kind.log" 2>&1 || { echo "run for $kind failed:"; tail -5 "$work/$kind.log"; exit 1; }
  count=$(grep -E '^(summary|totals):' "$out" | head -1 | awk '{print $2}')
  echo "$head head, $kind: $count instructions"
  [ -n "$count" ] && [ "$count" -gt 100000 ] || { echo "no instructions counted for $kind"; exit 1; }
  if [ -z "$first" ]; then first=$count; elif [ "$count" != "$first" ]; then
    echo "instruction count of infer depends on the input ($kind: $count, ${kinds[0]}: $first)"; exit 1; fi
done
echo "identical instruction counts for every input kind"
