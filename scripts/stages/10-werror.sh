#!/usr/bin/env bash
# Strict warnings as errors on the public headers (issue 8): -Wall -Wextra -Wpedantic -Wconversion
# -Wshadow -Werror, with g++ and clang++: one unit including every header under include/hallucinate/,
# then tests/reliability/strict_instantiation.cpp, which instantiates the core templates on several
# specs, at -O2 (some warnings need the optimiser). Eigen is a system include: its own
# warnings are not ours.
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" clang
out=$root/build/werror
mkdir -p "$out"
strict=(-std=c++17 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
includes=(-I"$root/include" -isystem /usr/include/eigen3)
start=$SECONDS
# One compiler's checks; g++ and clang++ run side by side (one core each), each with its own log.
check() {
  local cxx=$1 failed=0 extra=()
  # clang's -Wconversion also turns on -Wsign-conversion (gcc's does not). The core passes it (the
  # instantiation unit below gets no exception), but two in-progress train/ headers do not yet
  # (train/augment.hpp:52, train/state_dict.hpp:34 on 2026-12-13): the all-headers unit keeps this
  # exception until their owner fixes them.
  [ "$cxx" = clang++ ] && extra=(-Wno-sign-conversion)
  # Every header in one unit (one compile instead of forty; each also includes what it needs).
  if ! "$cxx" "${strict[@]}" "${extra[@]}" "${includes[@]}" -fsyntax-only "$out/all_headers.cpp"; then
    echo "10-werror: $cxx: the headers fail"
    failed=1
  fi
  if ! "$cxx" "${strict[@]}" "${includes[@]}" -O2 -c "$root/tests/reliability/strict_instantiation.cpp" \
       -o "$out/strict_instantiation.$cxx.o"; then
    echo "10-werror: $cxx: strict_instantiation.cpp fails"
    failed=1
  fi
  echo "10-werror: $cxx: $(wc -l < "$out/all_headers.cpp") headers and the instantiation unit done, $((SECONDS - start)) s"
  return $failed
}
headers=$(find "$root/include/hallucinate" -name '*.hpp' | sort)
sed -e "s|^$root/include/|#include <|" -e 's|$|>|' <<< "$headers" > "$out/all_headers.cpp"
check g++ > "$out/g++.log" 2>&1 & gcc_job=$!
check clang++ > "$out/clang++.log" 2>&1 & clang_job=$!
failed=0
wait $gcc_job || failed=1
wait $clang_job || failed=1
cat "$out/g++.log" "$out/clang++.log"
echo "10-werror: $((SECONDS - start)) s"
exit $failed
