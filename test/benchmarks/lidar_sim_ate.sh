#!/usr/bin/env bash
# Issue 3 must-show (simulated): LiDAR-only odometry on indoor_hall and outdoor_park.
# The simulator streams straight into the offline pipeline (no bag on disk), the LiDAR
# front-end's relative measurements (body frame, lidar::toBodyFrame) are composed by the dead_reckoning estimator
# (source odometry, sensor lidar), and evaluate_trajectory prints the ATE RMSE against the
# simulator's ground truth (SE(3) alignment).
#
#   test/benchmarks/lidar_sim_ate.sh [BIN_DIR] [DURATION_S=60] [OUT_DIR=/tmp/dfs_lidar_sim]
# BIN_DIR holds offline_runner and evaluate_trajectory (default: $DFS_WS/devel/lib/dynamic_fusion_slam).
# LIDAR_ARGS (environment): extra front-end flags for offline_runner, e.g. --lidar-imu-guess.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="${1:-${DFS_WS:-${TMPDIR:-/tmp}/dfs_ws}/devel/lib/dynamic_fusion_slam}"
DURATION="${2:-60}"
OUT="${3:-/tmp/dfs_lidar_sim}"
mkdir -p "${OUT}"
for tool in offline_runner evaluate_trajectory; do
  [[ -x "${BIN}/${tool}" ]] || { echo "missing ${BIN}/${tool} (build it first)" >&2; exit 1; }
done
summary=()
for scenario in indoor_hall outdoor_park; do
  prefix="${OUT}/${scenario}_lidar"
  echo "=== ${scenario}: ${DURATION} s, LiDAR-only odometry"
  "${BIN}/offline_runner" --scenario "${ROOT}/scenarios/${scenario}.yaml" --out "${prefix}" \
      --duration "${DURATION}" --lidar --estimator dead_reckoning --source odometry \
      --sensor lidar --no-odom ${LIDAR_ARGS:-}
  "${BIN}/evaluate_trajectory" --gt "${prefix}.gt.tum" --est "${prefix}.tum" --align se3 \
      --interpolate | tee "${prefix}_eval.txt"
  ate=$(grep -i -m1 "ate" "${prefix}_eval.txt" || true)
  summary+=("${scenario}: ${ate}")
done
echo "=== summary (LiDAR-only, ${DURATION} s each${LIDAR_ARGS:+, ${LIDAR_ARGS}})"
printf '%s\n' "${summary[@]}"
