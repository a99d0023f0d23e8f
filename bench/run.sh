#!/usr/bin/env bash
# The benchmark suite as one command: installs what it needs, builds with -O3 -march=native, runs
# every inference benchmark in ONE process (libtorch with OpenBLAS, one thread), and writes
# build/bench/results.json and build/bench/table.md (the table bench/README.md shows).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
bash "$root/scripts/install-deps.sh" libtorch-dev libopenblas0-pthread
build=${HALLUCINATE_BENCH_DIR:-$root/build/bench}
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DHALLUCINATE_BUILD_BENCHMARKS=ON > "$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j"$(nproc)" --target hallucinate_bench
# libtorch takes its BLAS from the libblas.so.3 alternative; OpenBLAS is its fastest setting here
# with one thread.
export OPENBLAS_NUM_THREADS=1
"$build/bench/hallucinate_bench" --benchmark_repetitions="${REPETITIONS:-5}" --benchmark_report_aggregates_only=true \
  --benchmark_out="$build/results.json" --benchmark_out_format=json "$@"
python3 "$root/bench/table.py" "$build/results.json" > "$build/table.md"
cat "$build/table.md"
