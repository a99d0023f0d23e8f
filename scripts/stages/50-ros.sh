#!/usr/bin/env bash
# ROS 1 integration: builds hallucinate_node, starts a roscore on 127.0.0.1 at a free port, runs the
# node, publishes the scans of a real CARMEN log and checks every reply (ros_scan_check).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bash "$root/scripts/install-deps.sh" ros-core libroscpp-dev libsensor-msgs-dev pkg-config gzip
build=${HALLUCINATE_BUILD_DIR:-$root/build/test}
logs=${HALLUCINATE_SHARED_DIR:-$root/../shared}/data/real-scans
if [ ! -e "$logs/aces.log.gz" ]; then
  echo "50-ros: no real logs in $logs: ROS integration test skipped"
  exit 0
fi

# The test build was configured before ROS was installed: configure again so that roscpp is found.
cmake -S "$root" -B "$build" > /dev/null
cmake --build "$build" -j"$(nproc)" --target hallucinate_node ros_scan_check hallucinate_goldens
node="$build/tools/ros/hallucinate_node"
check="$build/tools/ros/ros_scan_check"
[ -x "$node" ] || { echo "50-ros: hallucinate_node was not built (roscpp not found?)"; exit 1; }

weights="$root/weights/default.safetensors"
[ -e "$weights" ] || weights="$build/golden/authors_add_g2.safetensors"  # until the shipped model exists

work=$(mktemp -d)
core_pid="" node_pid=""
cleanup() {
  [ -n "$node_pid" ] && kill "$node_pid" 2>/dev/null || true
  [ -n "$core_pid" ] && kill "$core_pid" 2>/dev/null || true
  [ -n "$core_pid" ] && wait "$core_pid" 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOSTNAME=127.0.0.1 ROS_HOME="$work/ros_home"
gzip -dc "$logs/aces.log.gz" > "$work/aces.log"

roscore -p "$port" > "$work/roscore.log" 2>&1 &
core_pid=$!
"$node" _weights:="$weights" _mode:=fused _overlap:=32 > "$work/node.log" 2>&1 &
node_pid=$!

status=0
"$check" "$work/aces.log" --scans 100 --timeout 60 || status=$?
if [ "$status" -ne 0 ]; then
  echo "50-ros: FAILED ($status); node log:"; cat "$work/node.log"; echo "roscore log:"; tail -20 "$work/roscore.log"
  exit 1
fi
# A far risk level without its distance, and one below the risk level: a distributional model's node
# refuses to start, with one line, before it subscribes.
if [ "$weights" = "$root/weights/default.safetensors" ]; then
  for params in "_far_risk:=0.5" "_risk:=0.4 _far_risk:=0.3 _far_from:=3"; do
    # shellcheck disable=SC2086
    bad=0; timeout 30 "$node" __name:=hallucinate_bad _weights:="$weights" $params > "$work/bad.log" 2>&1 || bad=$?
    if [ "$bad" -ne 2 ] || [ "$(grep -c . "$work/bad.log")" -ne 1 ] || ! grep -q "hallucinate: ~far_risk" "$work/bad.log"; then
      echo "50-ros: FAILED: the node with $params exited $bad:"; cat "$work/bad.log"; exit 1
    fi
  done
fi
echo "50-ros: passed"
