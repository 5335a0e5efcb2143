#!/usr/bin/env bash
# Issue 4 must-show (simulated): stereo-only visual odometry on indoor_hall and outdoor_park.
# The simulator streams straight into the offline pipeline (no bag on disk), the visual
# front-end's relative measurements are composed by the dead_reckoning estimator
# (source odometry, sensor stereo), and evaluate_trajectory prints the ATE RMSE against the
# simulator's ground truth (SE(3) alignment).
#
#   test/benchmarks/visual_sim_ate.sh [BIN_DIR] [DURATION_S=60] [OUT_DIR=/tmp/dfs_visual_sim]
# BIN_DIR holds offline_runner and evaluate_trajectory (default: $DFS_WS/devel/lib/dynamic_fusion_slam).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
BIN="${1:-${DFS_WS:-${TMPDIR:-/tmp}/dfs_ws}/devel/lib/dynamic_fusion_slam}"
DURATION="${2:-60}"
OUT="${3:-/tmp/dfs_visual_sim}"
mkdir -p "${OUT}"
for tool in offline_runner evaluate_trajectory; do
  [[ -x "${BIN}/${tool}" ]] || { echo "missing ${BIN}/${tool} (build it first)" >&2; exit 1; }
done
summary=()
for scenario in indoor_hall outdoor_park; do
  prefix="${OUT}/${scenario}_stereo"
  echo "=== ${scenario}: ${DURATION} s, stereo-only odometry"
  "${BIN}/offline_runner" --scenario "${ROOT}/scenarios/${scenario}.yaml" --out "${prefix}" \
      --duration "${DURATION}" --visual stereo --estimator dead_reckoning --source odometry \
      --sensor stereo --no-odom
  "${BIN}/evaluate_trajectory" --gt "${prefix}.gt.tum" --est "${prefix}.tum" --align se3 \
      --interpolate | tee "${prefix}_eval.txt"
  ate=$(grep -i -m1 "ate" "${prefix}_eval.txt" || true)
  summary+=("${scenario}: ${ate}")
done
echo "=== summary (stereo-only, ${DURATION} s each)"
printf '%s\n' "${summary[@]}"
