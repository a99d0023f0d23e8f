#!/usr/bin/env bash
# The once-off long fuzz run (docs/reliability.md): each harness in turn, one fuzzer process at a
# time, on a working copy of its committed corpus; crashes go to <build>/long/<harness>/crashes/.
# Usage: tests/fuzz/long_run.sh <fuzz build dir> <harness>:<seconds> [<harness>:<seconds> ...]
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
build=$1
shift
for spec in "$@"; do
  h=${spec%%:*}
  seconds=${spec##*:}
  work=$build/long/$h
  mkdir -p "$work/corpus" "$work/crashes"
  cp -n "$here/corpus/$h/"* "$work/corpus/" 2>/dev/null || true
  dict=()
  [ -f "$here/$h.dict" ] && dict=(-dict="$here/$h.dict")
  echo "== $h for $seconds s, started $(date -u +%FT%TZ)"
  # -jobs/-workers make libFuzzer log to fuzz-0.log in the current directory: run inside $work.
  (cd "$work" && "$build/fuzz_$h" -workers=1 -jobs=1 -max_total_time="$seconds" -print_final_stats=1 \
     -timeout=10 -artifact_prefix="$work/crashes/" "${dict[@]}" "$work/corpus")
  rc=$?
  grep -vE '^#[0-9]+[[:space:]]+(NEW|REDUCE|pulse)' "$work/fuzz-0.log"
  echo "== $h exit $rc, finished $(date -u +%FT%TZ); corpus $(ls "$work/corpus" | wc -l) files; crashes $(ls "$work/crashes" | wc -l)"
done
