#!/usr/bin/env bash
# Installs every Debian 12 package dynamic_fusion_slam needs to build, test and run, idempotently.
# Packages already installed are not fetched again. Needs root (or sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake pkg-config googletest libgtest-dev ros-core-dev rosbash
  libnodeletlib-dev libnodeletlib-tools libnodelet-dev
  libdynamic-reconfigure-config-init-mutex-dev python3-dynamic-reconfigure
  libtf2-ros-dev libtf2-eigen-dev librostest-dev python3-rostest libpcl-conversions-dev
  libcv-bridge-dev libimage-transport-dev libmessage-filters-dev libdiagnostic-updater-dev
  libmrpt-maps-dev libmrpt-ros1bridge-dev liboctomap-dev libceres-dev libpcl-dev libopencv-dev
  libeigen3-dev libyaml-cpp-dev liblz4-dev python3-sensor-msgs python3-diagnostic-msgs python3-numpy python3-venv libnanoflann-dev
  python3-pip rviz xvfb xauth imagemagick libgl1-mesa-dri catkin-lint
)

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "[install_deps] all ${#PACKAGES[@]} packages already installed"
  exit 0
fi
echo "[install_deps] installing ${#missing[@]} missing packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "[install_deps] done"
