# Sourced by the scripts: the environment ROS 1 on Debian 12 needs, and the workspace layout.
# DFS_WS (default $TMPDIR/dfs_ws) is the catkin workspace outside the repository whose src/
# links to this checkout.
DFS_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export PATH="/usr/bin:/bin:${PATH}"            # Debian's python3 before any pyenv shim
export ROS_HOSTNAME="${ROS_HOSTNAME:-localhost}"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://localhost:11311}"
DFS_WS="${DFS_WS:-${TMPDIR:-/tmp}/dfs_ws}"
DFS_JOBS="${DFS_JOBS:-$(nproc)}"
export DFS_DATA_DIR="${DFS_DATA_DIR:-$(cd "${DFS_ROOT}/.." && pwd)/shared/data}"

dfs_log() { echo "[$(basename "$0")] $*"; }

dfs_build() {
  mkdir -p "${DFS_WS}/src"
  ln -sfn "${DFS_ROOT}" "${DFS_WS}/src/dynamic_fusion_slam"
  dfs_log "building in ${DFS_WS} with ${DFS_JOBS} jobs"
  (cd "${DFS_WS}" && catkin_make -j"${DFS_JOBS}" \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo \
      -DPYTHON_EXECUTABLE=/usr/bin/python3 -DPython3_EXECUTABLE=/usr/bin/python3 \
      -DDFS_DATA_DIR="${DFS_DATA_DIR}" "$@")
}

dfs_source_ws() {
  # devel/setup.bash is not safe under `set -u`
  set +u
  # shellcheck disable=SC1091
  source "${DFS_WS}/devel/setup.bash"
  set -u
}
