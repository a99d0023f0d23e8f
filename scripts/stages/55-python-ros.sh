#!/usr/bin/env bash
# The Python bag command against the C++ node (tests/python/test_ros_node.py): a roscore, the
# hallucinate_node of the test build, the scans of a real CARMEN log, the same ranges bit for bit.
# It needs ROS, which 50-ros.sh installs after the main ctest ran (there this test skipped).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" ros-core libroscpp-dev libsensor-msgs-dev pkg-config
build=${HALLUCINATE_BUILD_DIR:-$root/build/test}
cmake -S "$root" -B "$build" > /dev/null  # roscpp found now: the node and the test's environment
cmake --build "$build" -j"$(nproc)" --target hallucinate_node hallucinate_python hallucinate_cli hallucinate_goldens
ctest --test-dir "$build" --output-on-failure -R '^python_test_ros_node$'
