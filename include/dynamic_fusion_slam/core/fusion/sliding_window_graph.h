/**
 * @file sliding_window_graph.h
 * @brief The factor graph of the sliding-window estimator and its Ceres solve, without any of
 * the adaptive decisions (those are SensorAssessment's, applied by SlidingWindowEstimator):
 * keyframe nodes (graph_node.h), the IMU buffer and the preintegration edges between
 * consecutive nodes, measurement factors, conservative-mode priors, the marginalisation prior,
 * the solve under a time budget and the marginal covariances of the nodes.
 *
 * Losses: every factor except the (linear, Gaussian) marginalisation prior gets the robust
 * loss of Eq. 4 with lambda / sqrt(dim), dim the residual block's dimension: xi is then the
 * block's RMS whitened residual per component, so IMU (15) and pose (6) blocks are treated
 * alike at equal consistency. Measurement factors are scaled by their sensor's weight (Eq. 2).
 */
#pragma once

#include "dynamic_fusion_slam/core/fusion/graph_factors.h"
#include "dynamic_fusion_slam/core/fusion/graph_node.h"
#include "dynamic_fusion_slam/core/fusion/marginalization.h"
#include "dynamic_fusion_slam/core/imu/imu_preintegration.h"
#include "dynamic_fusion_slam/core/types.h"

#include <ceres/cost_function.h>
#include <ceres/loss_function.h>

#include <deque>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace dynamic_fusion_slam {
namespace core {

struct GraphOptions {
  int window_size = 10;              ///< nodes kept
  int max_iterations = 10;
  double time_budget = 0.02;         ///< [s] per solve
  bool robust_loss = true;
  double lambda_robust = 0.5;
  bool use_imu = true;
  PreintegrationOptions imu;
  MotionModelSigmas motion;
  double merge_tolerance = 2e-3;     ///< [s]
  double anchor_history = 60.0;      ///< [s]
  /// computeCovariances(): a marginalised pose an anchored factor holds fixed counts with the
  /// covariance it had when it left the window (false: as exact, the rule before 2026-12-21).
  bool anchor_uncertainty = true;
  double imu_keep = 2.0;             ///< [s] of IMU kept before the oldest node
};

struct GraphNode {
  double t = 0.0;
  NodeBlock x{};
  bool has_cov = false;
  Mat15 cov = Mat15::Identity();  ///< marginal covariance of the node (tangent), after a solve
};

/**
 * The frame of one chained front-end measurement (measurement_chain.h): the world pose of the
 * front-end's own frame as it was at the chain's anchor, one more pose block of the graph
 * (a NodeBlock whose velocity and biases are held at zero). Each chained measurement is a
 * relative-pose factor from it to its node with the covariance of that measurement alone;
 * the error the front-end had at the anchor is one factor from the frame to the anchor node,
 * counted once however many measurements the chain holds. A closed frame (its sensor started a
 * new chain) or one no factor uses any more is marginalised at the next slide, as a node is.
 *
 * Used when ChainOptions::frames is set (off by default). Without it each chained measurement
 * is a factor from the anchor node carrying the anchor's error too, and from the anchor's pose
 * held fixed once the anchor left the window (computeCovariances() then counts the covariance
 * the anchor had when it left, GraphOptions::anchor_uncertainty, but the solve does not move
 * it). Measured on the nine fault recordings (bench_fusion --seeds 3 --control, adaptive
 * fusion, 2026-12-21, before anchor_uncertainty): the share of poses inside their own 3 sigma
 * (ICI) goes from 0.17-0.33 to 0.72-0.79 in the corridor and from 0.26-0.80 to 0.90-0.95
 * elsewhere, but the corridor's fault-free runs are 15-20% less accurate
 * (0.084-0.104 against 0.071-0.085 m; the height drifts 0.16 m against 0.06 on seed 38): the
 * frame is re-estimated with the wheels and the stereo, whose errors are not white. With
 * ChainOptions::frame_anchor_scale 0.01 (the frame nearly tied to its anchor node, yet not
 * fixed once the node left the window) ICI is 0.75-0.96 and the corridor's fault-free runs
 * 0.068-0.091 m; outdoors adaptive fusion is 0.045-0.049 against 0.038-0.046 m without frames.
 * Most of the consistency comes from not holding the anchor's pose fixed.
 */
struct ChainFrame {
  std::string sensor_id;
  double anchor = 0.0;  ///< the anchor node's stamp
  NodeBlock x{};
  bool open = true;     ///< still takes measurements (a newer chain of its sensor closes it)
  bool has_cov = false;
  Mat6 cov = Mat6::Identity();  ///< marginal covariance of its pose, after a solve
};

struct SolveSummary {
  bool ok = false;
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;
  double ms = 0.0;
};

class SlidingWindowGraph {
 public:
  explicit SlidingWindowGraph(const GraphOptions& options);
  ~SlidingWindowGraph();
  void setOptions(const GraphOptions& options);
  const GraphOptions& options() const { return options_; }

  // --- IMU ---------------------------------------------------------------------------
  /// One body-frame sample (increasing stamps; others are ignored).
  void addImu(const ImuSample& s);
  double imuUntil() const;
  std::vector<ImuSample> imuSlice(double t0, double t1) const;
  /// Covariance scale of the IMU edges built from now on (>= 1).
  void setImuCovarianceScale(double s) { imu_cov_scale_ = s; }

  // --- nodes -------------------------------------------------------------------------
  bool empty() const { return nodes_.empty(); }
  int size() const { return static_cast<int>(nodes_.size()); }
  const GraphNode* newest() const;
  const GraphNode* oldest() const;
  /// The node within merge_tolerance of @p t, or nullptr.
  const GraphNode* find(double t) const;
  /// First node with the prior N(state, cov) (15x15 tangent covariance). Clears everything.
  void initialise(const NavState& state, const Mat15& cov);
  /// The node at @p t: an existing one within the tolerance, or a new one predicted from the
  /// node before it. nullptr (reason in @p why) when t is before the oldest node.
  const GraphNode* ensureNode(double t, std::string* why = nullptr);
  /// State at @p t >= oldest predicted from the node at or before it (IMU or motion model).
  NavState predict(double t) const;
  /// The pose of the node (in the window or marginalised) at @p t, within the tolerance.
  bool poseAt(double t, Pose3* pose) const;

  // --- factors -----------------------------------------------------------------------
  /// Relative factor between the nodes at ta and tb (both must exist), or anchored at the
  /// marginalised pose at ta. False when a node is missing or the covariance is bad.
  bool addRelative(const std::string& sensor_id, double ta, double tb, const Pose3& Z,
                   const Mat6& cov);
  /**
   * A chained measurement of @p sensor_id (@p Z: node tb in the front-end's frame at the
   * anchor ta, covariance @p cov) as a factor from the sensor's chain frame (ChainFrame) to
   * node tb. A chain frame anchored elsewhere is closed, and a new one made at node ta with
   * the factor frame -> ta of covariance @p anchor_cov (the front-end's error at the anchor).
   * False when node tb, or node ta for a new frame, is not in the window, or a covariance is bad.
   */
  bool addChained(const std::string& sensor_id, double ta, const Mat6& anchor_cov, double tb,
                  const Pose3& Z, const Mat6& cov);
  /// World pose of @p sensor_id's open chain frame anchored at @p ta, if there is one.
  bool chainFramePose(const std::string& sensor_id, double ta, Pose3* pose) const;
  /// Chain frames in the graph (open or waiting to be marginalised).
  int chainFrameCount() const { return static_cast<int>(frames_.size()); }
  /// Absolute pose factor T_map_body at tb.
  bool addAbsolute(const std::string& sensor_id, double tb, const Pose3& Z, const Mat6& cov);
  /// Conservative-mode priors between the nodes at ta < tb.
  bool addVelocityDecay(double ta, double tb, const Mat3& unobserved_world, double retain,
                        double sigma);
  /// Bias-drift information scale of the IMU edge ending at node tb.
  void setBiasHold(double tb, double scale);
  /// Measurement factors per sensor in the window.
  std::map<std::string, int> factorCounts() const;

  // --- solve -------------------------------------------------------------------------
  /// One solve; @p weights scale each sensor's measurement factors. A factor whose sensor is
  /// missing from @p weights keeps the weight last applied to it (1 when there was none).
  SolveSummary solve(const std::map<std::string, double>& weights);
  /// Marginal covariances of every node (sets has_cov). False when H is singular.
  bool computeCovariances(const std::map<std::string, double>& weights);
  /// Marginalises the oldest nodes while the window is larger than window_size.
  void marginaliseExcess(const std::map<std::string, double>& weights);
  int marginalisationFailures() const { return marginalisation_failures_; }
  /// Copy of the window's nodes (oldest first).
  std::vector<GraphNode> nodes() const;

 private:
  struct Edge;
  struct Factor;
  struct Problem;
  /// A pose block: the node at t (frame < 0) or the chain frame with that id.
  struct BlockRef {
    double t = 0.0;
    int frame = -1;
    bool operator==(const BlockRef& o) const { return frame == o.frame && (frame >= 0 || t == o.t); }
    bool operator<(const BlockRef& o) const { return frame != o.frame ? frame < o.frame : t < o.t; }
  };
  GraphNode* findMutable(double t);
  double* blockOf(const BlockRef& r);
  /// A factor's blocks, in its cost's order (empty when one of them is gone).
  std::vector<BlockRef> refsOf(const Factor& f) const;
  /// Marginalises one block (the oldest node or a chain frame) into the prior.
  void marginaliseBlock(const BlockRef& r, const std::map<std::string, double>& weights);
  /// The id of @p sensor_id's open chain frame anchored at @p ta, or -1.
  int openFrame(const std::string& sensor_id, double ta) const;
  /// Closed chain frames and those no factor uses any more.
  void marginaliseFrames(const std::map<std::string, double>& weights);
  void refreshEdges();
  /// @p anchor_blocks: each marginalised pose an anchored factor holds, that has a covariance,
  /// becomes a block with that covariance as its prior and the factor a relative one from it.
  std::unique_ptr<Problem> build(const std::map<std::string, double>& weights, bool anchor_blocks = false);
  /// The marginalised pose within merge_tolerance of @p t (history_.end() when none).
  std::map<double, Pose3>::const_iterator historyNear(double t) const;
  /// The marginalised pose within merge_tolerance of @p t and its covariance, if it has one.
  bool historyAt(double t, double* key, Pose3* pose, Mat6* cov) const;
  std::unique_ptr<ceres::LossFunction> lossFor(int dim, double weight) const;

  GraphOptions options_;
  NavStateManifold manifold_;
  std::map<double, GraphNode> nodes_;
  std::map<double, std::unique_ptr<Edge>> edges_;  ///< by start node time
  std::vector<std::unique_ptr<Factor>> factors_;
  std::unique_ptr<MarginalizationPrior> prior_;
  std::vector<BlockRef> prior_blocks_;
  std::map<int, ChainFrame> frames_;  ///< by id
  int next_frame_id_ = 0;
  std::map<double, Pose3> history_;  ///< marginalised poses
  std::map<double, Mat6> history_cov_;  ///< their marginal covariances when they left
  std::deque<ImuSample> imu_;
  std::map<double, double> pending_bias_hold_;  ///< bias-hold scale by edge end time
  double imu_cov_scale_ = 1.0;
  int marginalisation_failures_ = 0;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
