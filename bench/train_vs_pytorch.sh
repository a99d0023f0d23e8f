#!/bin/sh
# Training speed, C++ against PyTorch, in one run on this machine: seconds per epoch (batch 32, the
# paper's recipe) of bench/train_bench (Google Benchmark) and of python/train.py (Debian's PyTorch
# with OpenBLAS, OPENBLAS_NUM_THREADS=1; torch threads 1 and 2, the better one counts), and the ratio.
#   bench/train_vs_pytorch.sh BUILD_DIR [DATA_DIR]
# DATA_DIR holds train_x.npy / train_y.npy (the simulator's default dataset); without it, 27,904
# synthetic pairs (the paper's training-set size) are written to BUILD_DIR/bench_data first.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:?usage: $0 BUILD_DIR [DATA_DIR]}
data=${2:-}
py=/usr/bin/python3
if [ -z "$data" ]; then
  data=$build/bench_data
  mkdir -p "$data"
  $py - "$data" <<'PY'
import sys, numpy as np
rng = np.random.default_rng(0)
x = rng.uniform(0.3, 30.0, (27904, 126)).astype(np.float32)
np.save(sys.argv[1] + "/train_x.npy", x)
np.save(sys.argv[1] + "/train_y.npy", (x * rng.uniform(0.5, 1.0, x.shape)).astype(np.float32))
PY
fi
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg)"
HALLUCINATE_TRAIN_DATA=$data "$build/tools/train/train_bench" --benchmark_filter=train_epoch \
  --benchmark_format=csv 2>/dev/null | tee "$build/train_bench.csv" | grep -v '^name' || true
cpp=$(grep '^"train_epoch' "$build/train_bench.csv" | awk -F, 'NR==1 || $3 < best { best = $3 } END { print best }')
cpp_cpu=$(grep '^"train_epoch/config0/1/' "$build/train_bench.csv" | awk -F, '{ print $4 }')
best_torch=""
for threads in 1 2; do
  line=$(OPENBLAS_NUM_THREADS=1 $py "$here/python/train.py" --data "$data" --time-epochs 1 --threads $threads)
  echo "$line"
  t=$(echo "$line" | awk '{ print $2 }')
  [ "$threads" = 1 ] && torch_cpu=$(echo "$line" | awk '{ print $4 }')
  if [ -z "$best_torch" ] || awk "BEGIN { exit !($t < $best_torch) }"; then best_torch=$t; fi
done
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
awk "BEGIN { printf \"wall: C++ %.3f s/epoch, PyTorch (best setting) %.3f s/epoch: C++ is %.2fx faster\\n\", $cpp, $best_torch, $best_torch / $cpp }"
awk "BEGIN { printf \"CPU, one thread each (load-independent): C++ %.3f s/epoch, PyTorch %.3f s/epoch: %.2fx\\n\", $cpp_cpu, $torch_cpu, $torch_cpu / $cpp_cpu }"
