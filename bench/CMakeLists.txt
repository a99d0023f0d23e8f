# Google Benchmark suite; built with -O3 -march=native (the library itself forces no flags on users).
find_package(benchmark REQUIRED)
