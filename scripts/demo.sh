#!/usr/bin/env bash
# The main demo: installs the dependencies, builds, simulates a scenario with ground truth,
# runs the estimators the package has on it through the offline runner (the same core the
# nodelets run), evaluates each against the ground truth and prints the result table.
#   scripts/demo.sh [scenario.yaml] [duration_s]
set -euo pipefail
source "$(dirname "$0")/common.sh"

scenario="${1:-${DFS_ROOT}/scenarios/indoor_hall.yaml}"
duration="${2:-30}"

"${DFS_ROOT}/scripts/install_deps.sh"
dfs_build
dfs_source_ws
bin="${DFS_WS}/devel/lib/dynamic_fusion_slam"
out="${DFS_WS}/demo"
mkdir -p "${out}"
name="$(basename "${scenario}" .yaml)"
bag="${out}/${name}.bag"

dfs_log "simulating ${name} for ${duration} s (IMU 200 Hz, 3D LiDAR 10 Hz, wheel odometry; ground truth)"
"${bin}/simulate" --scenario "${scenario}" --out "${bag}" --duration "${duration}" --no-stereo

# Every estimator on the same bag: the dead-reckoning baselines, then the sliding-window fusion
# of IMU + wheels + LiDAR with the adaptive mechanisms on (the method) and off (static fusion).
imu_noise=(--imu-noise 0.005 0.05)  # the scenarios' consumer MEMS IMU
runs=("imu|IMU strapdown only|--source imu"
      "odometry|wheel odometry only|--source odometry"
      "imu_odometry|IMU attitude + wheel odometry|--source imu_odometry"
      "static|static fusion (IMU+wheels+LiDAR)|--estimator sliding_window --static --lidar"
      "adaptive|adaptive fusion (IMU+wheels+LiDAR)|--estimator sliding_window --lidar")
rows=()
for r in "${runs[@]}"; do
  IFS='|' read -r tag label args <<< "${r}"
  prefix="${out}/${name}_${tag}"
  dfs_log "running ${label}"
  # shellcheck disable=SC2086
  "${bin}/offline_runner" --bag "${bag}" --out "${prefix}" ${args} "${imu_noise[@]}" > "${prefix}_run.txt"
  "${bin}/evaluate_trajectory" --gt "${bag}.gt.tum" --est "${prefix}.tum" --json "${prefix}_eval.json" \
      > "${prefix}_eval.txt"
  rows+=("${label}|${prefix}")
done

echo
echo "Scenario ${name}, ${duration} s simulated; trajectories evaluated with SE(3) alignment."
printf '%-34s %10s %10s %10s %9s %14s\n' "estimator" "ATE [m]" "RPE [%]" "ATE [deg]" "tracking" "latency p50/p99 [ms]"
for row in "${rows[@]}"; do
  label="${row%%|*}"
  prefix="${row#*|}"
  /usr/bin/python3 - "${label}" "${prefix}" <<'PY'
import json, sys, re
label, prefix = sys.argv[1], sys.argv[2]
r = json.load(open(prefix + "_eval.json"))
run = open(prefix + "_run.txt").read()
m = re.search(r"median ([0-9.]+)\s+p99 ([0-9.]+)", run)
lat = "%s/%s" % (m.group(1), m.group(2)) if m else "n/a"
print("%-34s %10.3f %10.2f %10.2f %8.1f%% %14s" % (label, r["ate_m"]["rmse"], r["rpe"]["mean_pct"] or float("nan"),
      r["ate_rot_deg"]["rmse"], 100.0 * r["tracking"]["rate"], lat))
PY
done
echo
echo "Files: ${out} (bag, ground truth ${bag}.gt.tum, trajectories *.tum, latency and status CSVs)."
echo "Watch it live: roslaunch dynamic_fusion_slam dynamic_fusion_slam.launch bag:=${bag} stereo:=false lidar_clockwise:=false rviz:=true"
