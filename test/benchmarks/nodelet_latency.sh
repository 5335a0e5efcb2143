#!/usr/bin/env bash
# Issue 5 must-show (latency through the nodelets): measurement stamp to published odometry.
# Simulates a bag, plays it in real time (clock at 1 kHz) into the top launch (one manager:
# LiDAR and stereo front-ends, wheels, the adaptive fusion nodelet, mapping), and prints the
# fusion nodelet's latency figures from /diagnostics at the end of the bag: for every
# measurement the fusion processed, ROS time at the odometry published after it minus the
# measurement's stamp (its t_end). That includes the front-end's own processing, the
# transport through the manager, the wait for the IMU to cover the stamp and the solve.
# Resolution: the bag clock (1 ms).
#
#   test/benchmarks/nodelet_latency.sh [DEVEL_DIR] [DURATION_S=20] [SCENARIO=indoor_hall] [OUT_DIR]
# DEVEL_DIR: the workspace's devel/ (default $DFS_WS/devel). LAUNCH_ARGS (environment): more
# arguments for the top launch, e.g. "mapping:=false".
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
DEVEL="${1:-${DFS_WS:-${TMPDIR:-/tmp}/dfs_ws}/devel}"
DURATION="${2:-20}"
SCENARIO="${3:-indoor_hall}"
OUT="${4:-${TMPDIR:-/tmp}/dfs_nodelet_latency}"
export PATH="/usr/bin:/bin:${PATH}"
export ROS_HOSTNAME=localhost ROS_MASTER_URI="http://localhost:${DFS_LATENCY_PORT:-11411}"
[[ -f "${DEVEL}/setup.bash" ]] || { echo "missing ${DEVEL}/setup.bash (build first)" >&2; exit 1; }
set +u
# shellcheck disable=SC1091
source "${DEVEL}/setup.bash"
set -u
mkdir -p "${OUT}"
bag="${OUT}/${SCENARIO}_${DURATION}s.bag"
if [[ ! -f "${bag}" ]]; then
  echo "=== simulating ${SCENARIO}, ${DURATION} s -> ${bag}"
  "${DEVEL}/lib/dynamic_fusion_slam/simulate" --scenario "${ROOT}/scenarios/${SCENARIO}.yaml" \
      --out "${bag}" --duration "${DURATION}"
fi
echo "=== playing ${bag} in real time into the top launch"
roslaunch --port "${ROS_MASTER_URI##*:}" dynamic_fusion_slam dynamic_fusion_slam.launch \
    bag:="${bag}" clock_hz:=1000 lidar_clockwise:=false rviz:=false ${LAUNCH_ARGS:-} \
    > "${OUT}/roslaunch.log" 2>&1 &
launch_pid=$!
trap 'kill -INT ${launch_pid} 2>/dev/null || true; wait ${launch_pid} 2>/dev/null || true' EXIT
sleep 3
# The fusion nodelet's diagnostics entry carries latency_* keys (its status timer runs on the
# bag clock, so the last entry comes just before the bag ends): keep the latest, print it.
/usr/bin/python3 - "$(( DURATION + 10 ))" <<'PY'
import sys, time, rospy
from diagnostic_msgs.msg import DiagnosticArray
latest = {}
def cb(msg):
    for st in msg.status:
        kv = {v.key: v.value for v in st.values}
        if "latency_median_ms" in kv:
            latest["name"], latest["kv"] = st.name, kv
rospy.init_node("latency_probe", anonymous=True, disable_signals=True)
rospy.Subscriber("/diagnostics", DiagnosticArray, cb)
end = time.time() + float(sys.argv[1])
while time.time() < end:
    time.sleep(0.5)
if not latest:
    print("no latency figures on /diagnostics (see the roslaunch log)")
    sys.exit(1)
kv = latest["kv"]
print("fusion nodelet (%s): %s measurements, stamp to published odometry: mean %s ms, median %s ms, "
      "p99 %s ms, max %s ms" % (latest["name"], kv["latency_samples"], kv["latency_mean_ms"],
                                kv["latency_median_ms"], kv["latency_p99_ms"], kv["latency_max_ms"]))
for part, what in (("frontend", "stamp to arrival in the fusion (front-end + transport)"),
                   ("fusion", "arrival to published odometry (the fusion nodelet)")):
    p = "latency_%s_" % part
    if p + "median_ms" in kv:
        print("  %-12s %5s measurements: mean %s ms, median %s ms, p99 %s ms, max %s ms  [%s]"
              % (part, kv[p + "samples"], kv[p + "mean_ms"], kv[p + "median_ms"], kv[p + "p99_ms"],
                 kv[p + "max_ms"], what))
for key in sorted(kv):
    if key.startswith("latency_"):
        continue
    if key.endswith("_latency_median_ms"):
        sensor = key[:-len("_latency_median_ms")]
        p = sensor + "_latency_"
        print("  %-12s %5s measurements: mean %s ms, median %s ms, p99 %s ms, max %s ms"
              % (sensor, kv[p + "samples"], kv[p + "mean_ms"], kv[p + "median_ms"], kv[p + "p99_ms"],
                 kv[p + "max_ms"]))
PY
