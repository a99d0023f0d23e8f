#!/usr/bin/env bash
# Installs the Debian 12 packages the build and the tests need (root, or sudo). Idempotent and quiet
# when everything is there already. Extra packages may be passed as arguments.
set -euo pipefail
packages=(cmake g++ make libeigen3-dev doctest-dev libbenchmark-dev python3-torch python3-numpy
          python3-matplotlib libopenblas0-pthread valgrind gzip
          pybind11-dev python3-pybind11 python3-dev python3-rosbag python3-rospy python3-sensor-msgs "$@")  # the Python module
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "installing: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
