#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"

#include "sliding_window_graph_factor.h"

#include "dynamic_fusion_slam/core/fusion/inverse_blocks.h"
#include "dynamic_fusion_slam/core/fusion/robust_loss.h"

#include <ceres/crs_matrix.h>
#include <ceres/problem.h>
#include <ceres/solver.h>

#include <Eigen/Cholesky>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace dynamic_fusion_slam {
namespace core {

struct SlidingWindowGraph::Edge {
  double tj = 0.0;
  bool imu = false;
  ImuPreintegration pre;
  std::unique_ptr<ceres::CostFunction> cost;
  double cov_scale = 1.0;
  double bias_hold = 1.0;
  int dim = 15;
};

struct SlidingWindowGraph::Problem {
  std::unique_ptr<ceres::Problem> problem;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;  ///< the anchor blocks' (build())
  std::map<double, NodeBlock> anchors;  ///< marginalised poses as blocks, by stamp
  std::vector<double*> order;  ///< node blocks, oldest first, then frames, then anchors
};

SlidingWindowGraph::SlidingWindowGraph(const GraphOptions& options) : options_(options) {}
SlidingWindowGraph::~SlidingWindowGraph() = default;

void SlidingWindowGraph::setOptions(const GraphOptions& options) {
  const bool imu_changed = options.use_imu != options_.use_imu;
  options_ = options;
  if (imu_changed) edges_.clear();
}

// --- IMU ---------------------------------------------------------------------------------

void SlidingWindowGraph::addImu(const ImuSample& s) {
  if (!imu_.empty() && !(s.t > imu_.back().t)) return;
  imu_.push_back(s);
  const double keep_from =
      (nodes_.empty() ? s.t : nodes_.begin()->first) - std::max(options_.imu_keep, 0.1);
  while (imu_.size() > 2 && imu_[1].t < keep_from) imu_.pop_front();
}

double SlidingWindowGraph::imuUntil() const {
  return imu_.empty() ? -std::numeric_limits<double>::infinity() : imu_.back().t;
}

std::vector<ImuSample> SlidingWindowGraph::imuSlice(double t0, double t1) const {
  // The samples bounding [t0, t1] and those inside; sliceImuSamples interpolates the ends,
  // except inside a gap longer than max_sample_interval (empty: no IMU for that interval).
  const auto by_t = [](const ImuSample& s, double t) { return s.t < t; };
  auto first = std::lower_bound(imu_.begin(), imu_.end(), t0, by_t);
  if (first != imu_.begin() && (first == imu_.end() || first->t > t0)) --first;
  auto last = std::lower_bound(first, imu_.end(), t1, by_t);
  if (last != imu_.end()) ++last;
  return sliceImuSamples(std::vector<ImuSample>(first, last), t0, t1,
                         options_.imu.max_sample_interval);
}

// --- nodes -------------------------------------------------------------------------------

const GraphNode* SlidingWindowGraph::newest() const {
  return nodes_.empty() ? nullptr : &nodes_.rbegin()->second;
}

const GraphNode* SlidingWindowGraph::oldest() const {
  return nodes_.empty() ? nullptr : &nodes_.begin()->second;
}

GraphNode* SlidingWindowGraph::findMutable(double t) {
  auto it = nodes_.lower_bound(t - options_.merge_tolerance);
  if (it != nodes_.end() && std::abs(it->first - t) <= options_.merge_tolerance) return &it->second;
  return nullptr;
}

const GraphNode* SlidingWindowGraph::find(double t) const {
  return const_cast<SlidingWindowGraph*>(this)->findMutable(t);
}

void SlidingWindowGraph::initialise(const NavState& state, const Mat15& cov) {
  nodes_.clear();
  edges_.clear();
  factors_.clear();
  history_.clear();
  history_cov_.clear();
  frames_.clear();
  GraphNode n;
  n.t = state.t;
  n.x = packNode(state);
  n.cov = cov;
  n.has_cov = true;
  nodes_[n.t] = n;
  const Eigen::MatrixXd S = sqrtInformation(cov);
  prior_ = std::make_unique<MarginalizationPrior>(S, Eigen::VectorXd::Zero(kNodeTangent),
                                                  std::vector<NodeBlock>{n.x});
  prior_blocks_ = {BlockRef{n.t, -1}};
}

double* SlidingWindowGraph::blockOf(const BlockRef& r) {
  if (r.frame >= 0) {
    auto it = frames_.find(r.frame);
    return it == frames_.end() ? nullptr : it->second.x.data();
  }
  GraphNode* n = findMutable(r.t);
  return n ? n->x.data() : nullptr;
}

std::vector<SlidingWindowGraph::BlockRef> SlidingWindowGraph::refsOf(const Factor& f) const {
  std::vector<BlockRef> refs;
  const auto node = [&](double t) {
    const GraphNode* n = find(t);
    if (n) refs.push_back(BlockRef{n->t, -1});
    return n != nullptr;
  };
  const auto frame = [&]() {
    if (frames_.count(f.frame)) refs.push_back(BlockRef{0.0, f.frame});
    return frames_.count(f.frame) > 0;
  };
  bool ok = true;
  switch (f.type) {
    case Factor::Type::Relative:
      ok = (f.frame >= 0 ? frame() : node(f.ta)) && node(f.tb);
      break;
    case Factor::Type::Decay:
      ok = node(f.ta) && node(f.tb);
      break;
    case Factor::Type::FrameHold:
      ok = frame();
      break;
    default:
      ok = node(f.tb);
  }
  if (!ok) refs.clear();
  return refs;
}

NavState SlidingWindowGraph::predict(double t) const {
  if (nodes_.empty()) return NavState();
  auto it = nodes_.upper_bound(t);
  if (it != nodes_.begin()) --it;
  const GraphNode& from = it->second;
  NavState s = unpackNode(from.x.data(), from.t);
  const double dt = t - from.t;
  if (!(dt > 1e-9)) return s;
  if (options_.use_imu && imuUntil() >= t) {
    ImuPreintegration pre(options_.imu, s.gyro_bias, s.accel_bias);
    if (pre.integrateInterval(imuSlice(from.t, t), from.t, t)) {
      NavState p = pre.predict(s);
      p.t = t;
      return p;
    }
  }
  s.pose.translation() += s.velocity * dt;
  s.t = t;
  return s;
}

const GraphNode* SlidingWindowGraph::ensureNode(double t, std::string* why) {
  if (const GraphNode* n = find(t)) return n;
  if (nodes_.empty() || t < nodes_.begin()->first) {
    if (why) *why = "stamp before the window";
    return nullptr;
  }
  GraphNode n;
  n.t = t;
  n.x = packNode(predict(t));
  return &(nodes_[t] = n);
}

std::map<double, Pose3>::const_iterator SlidingWindowGraph::historyNear(double t) const {
  auto it = history_.lower_bound(t - options_.merge_tolerance);
  if (it != history_.end() && std::abs(it->first - t) > options_.merge_tolerance) it = history_.end();
  return it;
}

bool SlidingWindowGraph::historyAt(double t, double* key, Pose3* pose, Mat6* cov) const {
  auto it = historyNear(t);
  if (it == history_.end()) return false;
  auto c = history_cov_.find(it->first);
  if (c == history_cov_.end()) return false;
  *key = it->first;
  *pose = it->second;
  *cov = c->second;
  return true;
}

bool SlidingWindowGraph::poseAt(double t, Pose3* pose) const {
  if (const GraphNode* n = find(t)) {
    *pose = unpackNode(n->x.data(), n->t).pose;
    return true;
  }
  auto it = historyNear(t);
  if (it == history_.end()) return false;
  *pose = it->second;
  return true;
}

// --- factors -----------------------------------------------------------------------------

bool SlidingWindowGraph::addRelative(const std::string& sensor_id, double ta, double tb,
                                     const Pose3& Z, const Mat6& cov) {
  const GraphNode* b = find(tb);
  if (!b) return false;
  auto f = std::make_unique<Factor>();
  f->sensor_id = sensor_id;
  f->tb = b->t;
  if (const GraphNode* a = find(ta)) {
    if (!(a->t < b->t)) return false;
    f->type = Factor::Type::Relative;
    f->ta = a->t;
    f->cost.reset(makeRelativePoseFactor(Z, cov));
  } else {
    Pose3 anchor;
    if (!poseAt(ta, &anchor)) return false;
    f->type = Factor::Type::Anchored;
    f->ta = ta;
    f->z = Z;
    f->z_cov = cov;
    f->cost.reset(makeAnchoredPoseFactor(anchor, Z, cov));
  }
  if (!f->cost) return false;
  factors_.push_back(std::move(f));
  return true;
}

bool SlidingWindowGraph::addAbsolute(const std::string& sensor_id, double tb, const Pose3& Z,
                                     const Mat6& cov) {
  const GraphNode* b = find(tb);
  if (!b) return false;
  auto f = std::make_unique<Factor>();
  f->type = Factor::Type::Absolute;
  f->sensor_id = sensor_id;
  f->ta = f->tb = b->t;
  f->cost.reset(makeAnchoredPoseFactor(Pose3::Identity(), Z, cov));
  if (!f->cost) return false;
  factors_.push_back(std::move(f));
  return true;
}

bool SlidingWindowGraph::addVelocityDecay(double ta, double tb, const Mat3& U, double retain,
                                          double sigma) {
  const GraphNode* a = find(ta);
  const GraphNode* b = find(tb);
  if (!a || !b || !(a->t < b->t)) return false;
  auto f = std::make_unique<Factor>();
  f->type = Factor::Type::Decay;
  f->ta = a->t;
  f->tb = b->t;
  f->dim = 3;
  f->cost.reset(makeVelocityDecayFactor(U, retain, sigma));
  if (!f->cost) return false;
  factors_.push_back(std::move(f));
  return true;
}

void SlidingWindowGraph::setBiasHold(double tb, double scale) {
  pending_bias_hold_[tb] = scale;
  for (auto& kv : edges_) {
    // Forces the edge ending at tb to be rebuilt with the new scale at the next solve.
    if (std::abs(kv.second->tj - tb) <= options_.merge_tolerance) {
      kv.second->tj = -std::numeric_limits<double>::infinity();
    }
  }
}

std::map<std::string, int> SlidingWindowGraph::factorCounts() const {
  std::map<std::string, int> c;
  for (const auto& f : factors_) {
    if (!f->sensor_id.empty()) ++c[f->sensor_id];
  }
  return c;
}

std::vector<GraphNode> SlidingWindowGraph::nodes() const {
  std::vector<GraphNode> out;
  for (const auto& kv : nodes_) out.push_back(kv.second);
  return out;
}

// --- edges, problem, solve ----------------------------------------------------------------

void SlidingWindowGraph::refreshEdges() {
  for (auto it = edges_.begin(); it != edges_.end();) {
    it = nodes_.count(it->first) ? std::next(it) : edges_.erase(it);
  }
  for (auto it = nodes_.begin(); it != nodes_.end(); ++it) {
    auto next = std::next(it);
    if (next == nodes_.end()) break;
    const double ti = it->first, tj = next->first;
    const NavState si = unpackNode(it->second.x.data(), ti);
    std::unique_ptr<Edge>& e = edges_[ti];
    bool rebuild = !e || e->tj != tj;
    if (!rebuild && !e->imu && options_.use_imu && imuUntil() >= tj) rebuild = true;
    if (!rebuild && e->imu) {
      rebuild = (si.gyro_bias - e->pre.gyroBias()).norm() > 2e-3 ||
                (si.accel_bias - e->pre.accelBias()).norm() > 5e-2;
    }
    if (!rebuild) continue;
    auto fresh = std::make_unique<Edge>();
    fresh->tj = tj;
    fresh->cov_scale = e ? e->cov_scale : imu_cov_scale_;
    auto hold = pending_bias_hold_.find(tj);
    fresh->bias_hold = hold != pending_bias_hold_.end() ? hold->second : (e ? e->bias_hold : 1.0);
    if (options_.use_imu && imuUntil() >= tj) {
      ImuPreintegration pre(options_.imu, si.gyro_bias, si.accel_bias);
      if (pre.integrateInterval(imuSlice(ti, tj), ti, tj)) {
        fresh->pre = pre;
        fresh->cost.reset(makeImuFactor(pre, fresh->cov_scale, fresh->bias_hold));
        fresh->imu = static_cast<bool>(fresh->cost);
      }
    }
    if (!fresh->cost) fresh->cost.reset(makeMotionModelFactor(tj - ti, options_.motion));
    e = std::move(fresh);
  }
  for (auto it = pending_bias_hold_.begin(); it != pending_bias_hold_.end();) {
    it = it->first < (nodes_.empty() ? 0.0 : nodes_.begin()->first) ? pending_bias_hold_.erase(it)
                                                                   : std::next(it);
  }
}

std::unique_ptr<ceres::LossFunction> SlidingWindowGraph::lossFor(int dim, double weight) const {
  ceres::LossFunction* base = nullptr;
  if (options_.robust_loss && options_.lambda_robust > 0.0) {
    base = new AdaptiveRobustLoss(options_.lambda_robust / std::sqrt(std::max(dim, 1)));
  }
  if (weight == 1.0) return std::unique_ptr<ceres::LossFunction>(base);
  return std::make_unique<ceres::ScaledLoss>(base, weight, ceres::TAKE_OWNERSHIP);
}

std::unique_ptr<SlidingWindowGraph::Problem> SlidingWindowGraph::build(
    const std::map<std::string, double>& weights, bool anchor_blocks) {
  refreshEdges();
  auto P = std::make_unique<Problem>();
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  P->problem = std::make_unique<ceres::Problem>(po);
  for (auto& kv : nodes_) {
    P->problem->AddParameterBlock(kv.second.x.data(), kNodeSize, &manifold_);
    P->order.push_back(kv.second.x.data());
  }
  for (auto& kv : frames_) {
    P->problem->AddParameterBlock(kv.second.x.data(), kNodeSize, &manifold_);
    P->order.push_back(kv.second.x.data());
  }
  if (prior_) {
    std::vector<double*> blocks;
    for (const BlockRef& r : prior_blocks_) {
      double* x = blockOf(r);
      if (!x) break;
      blocks.push_back(x);
    }
    if (blocks.size() == prior_blocks_.size()) P->problem->AddResidualBlock(prior_.get(), nullptr, blocks);
  }
  for (auto& kv : edges_) {
    GraphNode* a = findMutable(kv.first);
    GraphNode* b = findMutable(kv.second->tj);
    if (!a || !b || !kv.second->cost) continue;
    P->losses.push_back(lossFor(kv.second->dim, 1.0));
    P->problem->AddResidualBlock(kv.second->cost.get(), P->losses.back().get(), a->x.data(),
                                 b->x.data());
  }
  for (auto& f : factors_) {
    const double w = f->weightFrom(weights);
    if (!(w > 0.0)) continue;
    const std::vector<BlockRef> refs = refsOf(*f);
    if (refs.empty()) continue;
    std::vector<double*> blocks;
    for (const BlockRef& r : refs) blocks.push_back(blockOf(r));
    P->losses.push_back(f->unweighted() ? nullptr : lossFor(f->dim, w));
    double key = 0.0;
    Pose3 pose;
    Mat6 cov;
    // The relative cost from the anchor's block; when it cannot be made the factor stays as it
    // is in the solve, its anchor counted as exact (it was made from the same z_cov: not seen).
    std::unique_ptr<ceres::CostFunction> relative;
    if (anchor_blocks && f->type == Factor::Type::Anchored && historyAt(f->ta, &key, &pose, &cov)) {
      relative.reset(makeRelativePoseFactor(f->z, f->z_cov));
    }
    if (relative) {
      auto it = P->anchors.find(key);
      if (it == P->anchors.end()) {
        NavState s;
        s.t = key;
        s.pose = pose;
        it = P->anchors.emplace(key, packNode(s)).first;
        P->problem->AddParameterBlock(it->second.data(), kNodeSize, &manifold_);
        P->order.push_back(it->second.data());
        Mat15 prior = Mat15::Identity() * 1e-6;  // velocity and biases held: no factor uses them
        prior.topLeftCorner<6, 6>() = cov;
        P->costs.push_back(std::make_unique<MarginalizationPrior>(
            sqrtInformation(prior), Eigen::VectorXd::Zero(kNodeTangent), std::vector<NodeBlock>{it->second}));
        P->problem->AddResidualBlock(P->costs.back().get(), nullptr, it->second.data());
      }
      P->costs.push_back(std::move(relative));
      P->problem->AddResidualBlock(P->costs.back().get(), P->losses.back().get(), it->second.data(),
                                   blocks[0]);
      continue;
    }
    P->problem->AddResidualBlock(f->cost.get(), P->losses.back().get(), blocks);
  }
  return P;
}

SolveSummary SlidingWindowGraph::solve(const std::map<std::string, double>& weights) {
  const auto t0 = std::chrono::steady_clock::now();
  SolveSummary out;
  if (nodes_.empty()) return out;
  const std::map<double, GraphNode> backup = nodes_;
  const std::map<int, ChainFrame> frames_backup = frames_;
  auto P = build(weights);
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  so.max_num_iterations = std::max(options_.max_iterations, 1);
  so.max_solver_time_in_seconds = std::max(options_.time_budget, 1e-4);
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  // The window starts next to its optimum (the previous solve plus one prediction): stop
  // once the cost changes by less than 1e-5 relatively.
  so.function_tolerance = 1e-5;
  so.parameter_tolerance = 1e-7;
  ceres::Solver::Summary summary;
  ceres::Solve(so, P->problem.get(), &summary);
  out.iterations = static_cast<int>(summary.iterations.size());
  out.initial_cost = summary.initial_cost;
  out.final_cost = summary.final_cost;
  out.ok = summary.IsSolutionUsable();
  for (const auto& kv : nodes_) {
    if (!std::all_of(kv.second.x.begin(), kv.second.x.end(),
                     [](double v) { return std::isfinite(v); })) {
      out.ok = false;
    }
  }
  for (const auto& kv : frames_) {
    if (!std::all_of(kv.second.x.begin(), kv.second.x.end(), [](double v) { return std::isfinite(v); })) {
      out.ok = false;
    }
  }
  if (!out.ok) {  // never let a failed solve into the state
    nodes_ = backup;
    frames_ = frames_backup;
  }
  out.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

bool SlidingWindowGraph::computeCovariances(const std::map<std::string, double>& weights) {
  if (nodes_.empty()) return false;
  auto P = build(weights, options_.anchor_uncertainty);
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = P->order;
  eo.apply_loss_function = true;
  ceres::CRSMatrix crs;
  if (!P->problem->Evaluate(eo, nullptr, nullptr, nullptr, &crs)) return false;
  const int n = crs.num_cols;
  if (n != kNodeTangent * static_cast<int>(nodes_.size() + frames_.size() + P->anchors.size())) return false;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  addNormalLower(crs.rows, crs.cols, crs.values, &H);
  std::vector<Eigen::MatrixXd> blocks;
  if (!diagonalBlocksOfInverse(H, kNodeTangent, &blocks)) return false;
  std::size_t k = 0;
  for (auto& kv : nodes_) {
    kv.second.cov = blocks[k++];
    kv.second.has_cov = true;
  }
  for (auto& kv : frames_) {
    kv.second.cov = blocks[k++].topLeftCorner<6, 6>();
    kv.second.has_cov = true;
  }
  return true;
}

void SlidingWindowGraph::marginaliseExcess(const std::map<std::string, double>& weights) {
  marginaliseFrames(weights);
  while (static_cast<int>(nodes_.size()) > std::max(options_.window_size, 2)) {
    marginaliseBlock(BlockRef{nodes_.begin()->first, -1}, weights);
  }
  if (!nodes_.empty()) {
    const double oldest_t = nodes_.begin()->first;
    while (!history_.empty() && history_.begin()->first < oldest_t - options_.anchor_history) {
      history_cov_.erase(history_.begin()->first);
      history_.erase(history_.begin());
    }
  }
}

void SlidingWindowGraph::marginaliseBlock(const BlockRef& gone, const std::map<std::string, double>& weights) {
  refreshEdges();
  double* x0 = blockOf(gone);
  if (!x0) return;
  std::vector<ResidualTerm> terms;
  std::vector<std::unique_ptr<ceres::LossFunction>> losses;
  std::vector<BlockRef> kept_refs;
  const auto keep = [&](const BlockRef& r) {
    if (!(r == gone) && std::find(kept_refs.begin(), kept_refs.end(), r) == kept_refs.end()) kept_refs.push_back(r);
  };
  // The prior always (its blocks are kept when it does not hold the one that goes).
  if (prior_) {
    ResidualTerm term;
    term.cost = prior_.get();
    for (const BlockRef& r : prior_blocks_) term.blocks.push_back(blockOf(r));
    if (std::all_of(term.blocks.begin(), term.blocks.end(), [](double* b) { return b != nullptr; })) {
      for (const BlockRef& r : prior_blocks_) keep(r);
      terms.push_back(term);
    }
  }
  if (gone.frame < 0) {
    auto e = edges_.find(gone.t);
    if (e != edges_.end() && e->second->cost && findMutable(e->second->tj)) {
      losses.push_back(lossFor(e->second->dim, 1.0));
      terms.push_back({e->second->cost.get(), losses.back().get(), {x0, findMutable(e->second->tj)->x.data()}});
      keep(BlockRef{e->second->tj, -1});
    }
  }
  const auto touches = [&gone](const std::vector<BlockRef>& refs) {
    return std::find(refs.begin(), refs.end(), gone) != refs.end();
  };
  for (const auto& f : factors_) {
    const std::vector<BlockRef> refs = refsOf(*f);
    if (!touches(refs)) continue;
    const double w = f->weightFrom(weights);
    if (!(w > 0.0)) continue;
    losses.push_back(f->unweighted() ? nullptr : lossFor(f->dim, w));
    ResidualTerm term{f->cost.get(), losses.back().get(), {}};
    for (const BlockRef& r : refs) {
      term.blocks.push_back(blockOf(r));
      keep(r);
    }
    terms.push_back(term);
  }
  std::sort(kept_refs.begin(), kept_refs.end());
  std::vector<double*> kept;
  for (const BlockRef& r : kept_refs) kept.push_back(blockOf(r));
  std::string why;
  std::unique_ptr<MarginalizationPrior> prior =
      kept.empty() ? nullptr : marginalize(terms, {x0}, kept, &why);
  // Remove what touched the block, and the block.
  factors_.erase(std::remove_if(factors_.begin(), factors_.end(),
                                [&](const std::unique_ptr<Factor>& f) {
                                  const std::vector<BlockRef> refs = refsOf(*f);
                                  return refs.empty() || touches(refs);
                                }),
                 factors_.end());
  if (gone.frame >= 0) {
    frames_.erase(gone.frame);
  } else {
    auto first = nodes_.find(gone.t);
    history_[gone.t] = unpackNode(x0, gone.t).pose;
    if (first->second.has_cov) history_cov_[gone.t] = first->second.cov.topLeftCorner<6, 6>();
    edges_.erase(gone.t);
    nodes_.erase(first);
  }
  if (prior) {
    prior_ = std::move(prior);
    prior_blocks_ = kept_refs;
  } else if (!nodes_.empty()) {
    // Keep the gauge fixed: a prior on the oldest node from its marginal covariance.
    ++marginalisation_failures_;
    GraphNode& n = nodes_.begin()->second;
    const Mat15 cov = n.has_cov ? n.cov : Mat15::Identity() * 1e-4;
    prior_ = std::make_unique<MarginalizationPrior>(sqrtInformation(cov),
                                                    Eigen::VectorXd::Zero(kNodeTangent),
                                                    std::vector<NodeBlock>{n.x});
    prior_blocks_ = {BlockRef{n.t, -1}};
  }
}

}  // namespace core
}  // namespace dynamic_fusion_slam
