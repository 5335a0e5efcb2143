#include "dynamic_fusion_slam/core/fusion/sliding_window_estimator.h"

#include "dynamic_fusion_slam/core/fusion/degeneracy_inflation.h"
#include "dynamic_fusion_slam/core/fusion/motion_prediction.h"
#include "dynamic_fusion_slam/core/fusion/odometry_buffer.h"
#include "dynamic_fusion_slam/core/fusion/sliding_window_graph.h"
#include "dynamic_fusion_slam/core/imu/strapdown.h"
#include "dynamic_fusion_slam/core/imu/unscented_transform.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <limits>
#include <map>

namespace dynamic_fusion_slam {
namespace core {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// IMU samples between two evaluations of the IMU noise statistics.
constexpr int kImuNoiseEvery = 20;
/// Largest IMU covariance inflation from the measured noise.
constexpr double kMaxImuInflation = 1e4;
/// Solve records kept (the oldest half is dropped beyond it: hours of running stay bounded).
constexpr std::size_t kMaxSolveRecords = 200000;

GraphOptions graphOptions(const SlidingWindowOptions& o) {
  GraphOptions g;
  g.window_size = o.adaptive.window_size;
  g.max_iterations = o.adaptive.max_iterations;
  g.time_budget = o.adaptive.solver_time_budget;
  g.robust_loss = o.adaptive.enable_robust_loss;
  g.lambda_robust = o.adaptive.lambda_robust;
  g.use_imu = o.use_imu;
  g.imu = o.imu;
  g.motion = o.motion;
  g.merge_tolerance = o.node_merge_tolerance;
  g.anchor_history = o.anchor_history;
  g.anchor_uncertainty = o.anchor_uncertainty;
  return g;
}

ImuFilterOptions imuFilterOptions() {
  ImuFilterOptions f;
  f.nominal_period = 0.0;  // estimated from the stream
  f.debias = false;        // the graph owns the biases
  return f;
}

double sq(double x) { return x * x; }

}  // namespace

struct SlidingWindowEstimator::Impl {
  explicit Impl(const SlidingWindowOptions& o)
      : options(o),
        graph(graphOptions(o)),
        assessment(o.adaptive),
        imu_filter(imuFilterOptions()),
        chains(o.effectiveChain()) {}

  SlidingWindowOptions options;
  SlidingWindowGraph graph;
  SensorAssessment assessment;
  ImuFilter imu_filter;
  MeasurementChains chains;
  StampGuard stamps;
  FusionStatus status;
  bool initialised = false;
  std::vector<ImuSample> init_buffer;
  std::map<std::string, OdometryBuffer> odometry;
  std::map<std::string, double> odometry_done;  ///< node time up to which odometry is fused
  std::deque<std::pair<SensorMeasurement, double>> pending;  ///< with the input time it arrived
  std::map<double, std::map<std::string, InnovationSample>> step_innovations;
  std::map<std::string, SensorObservability> observability;
  std::vector<SolveRecord> records;
  NavState output;
  Mat6 output_cov = Mat6::Identity() * 1e-6;
  double latest_input = -kInf;
  double imu_cov_scale = 1.0;
  int imu_count = 0;
  FusionMode mode = FusionMode::Normal;
  bool reanchor_pending = false;
  int solves = 0;
  long record_count = 0;
  // --- helpers ---------------------------------------------------------------------------
  SensorStatus& statusOf(const std::string& id, SensorKind kind) {
    return statusEntry(status, id, kind);
  }

  bool fused(const std::string& id) const {
    return options.sensors.empty() || options.sensors.count(id) > 0;
  }

  Mat15 initialCovariance(bool moving = false) const {
    const double sv = moving ? std::max(options.init_sigma_velocity, options.moving_init_sigma_velocity)
                             : options.init_sigma_velocity;
    const double st = moving ? std::max(options.init_sigma_tilt, 0.1) : options.init_sigma_tilt;
    Vec15 d;
    d << Vec3::Constant(sq(options.init_sigma_position)), Vec3(sq(st), sq(st), sq(options.init_sigma_yaw)),
        Vec3::Constant(sq(sv)),
        Vec3::Constant(sq(options.init_sigma_gyro_bias)),
        Vec3::Constant(sq(options.init_sigma_accel_bias));
    return d.asDiagonal();
  }

  /// @p moving: the IMU initialisation found the robot moving (velocity and tilt unknown).
  void initialise(const NavState& s, bool moving = false) {
    graph.initialise(s, initialCovariance(moving));
    initialised = true;
    init_buffer.clear();
    output = s;
    step_innovations.clear();
    odometry_done.clear();
  }

  /// Current weights of the sensors that report. A Failed sensor is left out: its factors
  /// still in the window keep the weight they had (a timeout must not retract the measurements
  /// made before it; zeroing them made the corridor's state jump by 0.1 m at a wheel dropout).
  std::map<std::string, double> weights() const {
    std::map<std::string, double> w;
    for (const auto& s : status.sensors) {
      if (s.kind == SensorKind::Imu || assessment.state(s.sensor_id) == SensorState::Failed) continue;
      w[s.sensor_id] = assessment.weight(s.sensor_id);
    }
    return w;
  }

  void updateOutput() {
    const GraphNode* n = graph.newest();
    if (!n) return;
    const double t = options.use_imu ? std::max(n->t, graph.imuUntil()) : n->t;
    output = graph.predict(t);
    if (n->has_cov) output_cov = n->cov.topLeftCorner<6, 6>();
  }

  /// 6x6 covariance of the relative motion a -> b predicted from node a (motion_prediction.h).
  Mat6 predictionCovariance(double ta, double tb, const NavState& state_b) const {
    return predictRelativeMotionCovariance(graph, options, imu_cov_scale, initialCovariance(), ta, tb, state_b);
  }

  /**
   * Whether @p chain (anchor -> node b) agrees with the estimate: its innovation against the
   * chain's covariance plus node b's uncertainty (its marginal, else node a's, plus the
   * prediction a -> b), without its roll and pitch (untiltedMahalanobisSquared). If not, the
   * chain is restarted with its last step (fused alone).
   * Part of the innovation gate (Eq. 3): without it every chain is taken as it is.
   */
  bool chainConsistent(const SensorMeasurement& step, const SensorMeasurement& chain, double ta,
                       const NavState& sb, double scale) {
    if (!options.adaptive.enable_innovation_gate) return true;
    Pose3 anchor;
    if (!graph.chainFramePose(step.sensor_id, chain.t_start, &anchor) && !graph.poseAt(chain.t_start, &anchor)) {
      return false;
    }
    const GraphNode* b = graph.find(sb.t);
    const GraphNode* a = graph.find(ta);
    Mat6 P = predictionCovariance(ta, sb.t, sb);
    Mat6 J = Mat6::Identity();  // world position -> body frame at b, as the innovation
    J.topLeftCorner<3, 3>() = sb.pose.linear().transpose();
    if (b && b->has_cov) {
      P = J * b->cov.topLeftCorner<6, 6>() * J.transpose();
    } else if (a && a->has_cov) {
      P += J * a->cov.topLeftCorner<6, 6>() * J.transpose();
    }
    const Vec6 nu = relativePoseError(chain.pose, anchor, sb.pose);
    const Mat6 S = chain.covariance * scale + P;
    if (chains.consistent(untiltedMahalanobisSquared(nu, S, sb.pose.linear()))) return true;
    chains.restartWith(step);
    return false;
  }

  /// Per-sensor judgement and (when accepted) the factor. Returns whether it was fused.
  bool fuse(const SensorMeasurement& m, double ta, double tb, std::string* why,
            const SensorMeasurement* chain = nullptr) {
    Pose3 Ta = Pose3::Identity();
    if (!m.absolute && !graph.poseAt(ta, &Ta)) {
      if (why) *why = m.sensor_id + " measurement refused: start outside the window history";
      return false;
    }
    const GraphNode* b = graph.find(tb);
    if (!b) return false;
    const NavState sb = unpackNode(b->x.data(), b->t);
    const Vec6 nu = relativePoseError(m.pose, Ta, sb.pose);
    const Mat6 P = m.absolute ? Mat6(b->has_cov ? b->cov.topLeftCorner<6, 6>()
                                                : Mat6(Mat6::Identity() * 1e-2))
                              : predictionCovariance(ta, tb, sb);
    const Mat6 Sigma = P + m.covariance;
    AssessmentInput in;
    in.sensor_id = m.sensor_id;
    in.kind = m.kind;
    in.t = m.t_end;
    in.valid = true;
    in.innovation = nu;
    in.covariance = Sigma;
    in.quality = m.quality;
    const AssessmentResult r = assessment.assess(in, mode);
    InnovationSample& sample = step_innovations[b->t][m.sensor_id];
    sample.innovation = nu;
    sample.prediction_share = predictionShare(P, Sigma);
    SensorObservability& o = observability[m.sensor_id];
    o.degeneracy = m.quality.degeneracy;
    o.degenerate_direction = m.quality.degenerate_direction;
    SensorStatus& st = statusOf(m.sensor_id, m.kind);
    if (!r.accept) {
      ++st.rejected;
      if (why) *why = m.sensor_id + " measurement refused: " + (r.gated ? "innovation gate" : "not fusable");
      return false;
    }
    double scale = r.covariance_scale;
    if (reanchor_pending && options.adaptive.enable_fault_tolerance) {
      // Leaving conservative mode: the correction is limited to reanchor_sigma.
      const Mat6 S = Sigma - m.covariance + m.covariance * scale;
      const double d = std::sqrt(std::max(mahalanobisSquared(nu, S), 0.0));
      const double k = options.adaptive.reanchor_sigma;
      if (std::isfinite(d) && d > k) scale *= sq(d / k);
      reanchor_pending = false;
    }
    const Mat6 cov = m.covariance * scale;
    bool ok;
    if (m.absolute) {
      ok = graph.addAbsolute(m.sensor_id, tb, m.pose, cov);
    } else if (chain) {
      // A chain longer than its step is tested first; one that fails restarts with the step.
      const bool spans = chain->t_start < ta - options.node_merge_tolerance;
      const bool kept = !spans || chainConsistent(m, *chain, ta, sb, scale);
      if (options.chain.frames) {  // against the chain's frame; a restarted chain's starts at ta
        const double k = options.chain.frame_anchor_scale * scale;
        ok = kept ? graph.addChained(m.sensor_id, chain->t_start, chains.anchorCovariance(m.sensor_id) * k,
                                     tb, chain->pose, chain->covariance * scale)
                  : graph.addChained(m.sensor_id, ta, m.covariance * k, tb, m.pose, cov);
        if (!ok) ok = graph.addRelative(m.sensor_id, ta, tb, m.pose, cov);
      } else if (spans && kept) {
        ok = graph.addRelative(m.sensor_id, chain->t_start, tb, chain->pose, chain->covariance * scale);
      } else {
        ok = graph.addRelative(m.sensor_id, ta, tb, m.pose, cov);
      }
    } else {
      ok = graph.addRelative(m.sensor_id, ta, tb, m.pose, cov);
    }
    if (ok) ++st.accepted;
    return ok;
  }

  /// Odometry factors for every node pair the buffer now covers.
  void fuseOdometry(const std::string& id) {
    auto buf = odometry.find(id);
    if (buf == odometry.end()) return;
    const std::vector<GraphNode> nodes = graph.nodes();
    double& done = odometry_done.emplace(id, -kInf).first->second;
    for (std::size_t k = 1; k < nodes.size(); ++k) {
      const double ti = nodes[k - 1].t, tj = nodes[k].t;
      if (tj <= done || buf->second.coveredUntil() < tj - options.node_merge_tolerance) continue;
      SensorMeasurement z;
      if (buf->second.compose(ti, std::min(tj, buf->second.coveredUntil()), &z)) {
        z.t_end = tj;
        fuse(z, ti, tj, nullptr);
      }
      done = tj;
    }
  }

  /// Everything that follows the creation of a new newest node at @p t.
  void onNewNode(double t, double previous) {
    for (auto it = step_innovations.begin(); it != step_innovations.end() && it->first < t;) {
      assessment.endStep(it->second);
      it = step_innovations.erase(it);
    }
    if (mode == FusionMode::Conservative && options.adaptive.enable_fault_tolerance &&
        previous > -kInf) {
      const GraphNode* a = graph.find(previous);
      if (a) {
        const Mat3 R = unpackNode(a->x.data(), a->t).pose.linear();
        const Mat3 U = R * assessment.lastDecision().unobserved * R.transpose();
        const double dt = t - previous;
        const double retain = std::exp(-options.adaptive.conservative_velocity_decay * dt);
        const double sigma = std::max(options.imu.accel_noise_density, 1e-3) * std::sqrt(imu_cov_scale) *
                                 std::sqrt(std::max(dt, 1e-3)) * 10.0;
        graph.addVelocityDecay(previous, t, U, retain, sigma);
        graph.setBiasHold(t, options.conservative_bias_hold);
      }
    }
  }

  const GraphNode* node(double t, std::string* why) {
    const GraphNode* before = graph.newest();
    const double prev = before ? before->t : -kInf;
    const GraphNode* n = graph.ensureNode(t, why);
    if (n && n->t > prev + options.node_merge_tolerance) onNewNode(n->t, prev);
    return graph.find(t);
  }

  void solveAndSlide(const std::string& sensor, double t, double wait, bool accepted,
                     std::chrono::steady_clock::time_point t0) {
    for (const auto& kv : odometry) fuseOdometry(kv.first);
    const FusionMode before = mode;
    mode = assessment.decideMode(observability);
    if (before == FusionMode::Conservative && mode != FusionMode::Conservative) reanchor_pending = true;
    const std::map<std::string, double> w = weights();
    using Clock = std::chrono::steady_clock;
    const auto ms = [](Clock::time_point a, Clock::time_point b) {
      return std::chrono::duration<double, std::milli>(b - a).count();
    };
    const auto c0 = Clock::now();
    const SolveSummary s = graph.solve(w);
    const auto c1 = Clock::now();
    graph.marginaliseExcess(w);
    const auto c2 = Clock::now();
    if (++solves % std::max(options.covariance_every, 1) == 1 || options.covariance_every <= 1 ||
        !graph.newest()->has_cov) {
      graph.computeCovariances(w);
    }
    const auto c3 = Clock::now();
    updateOutput();
    SolveRecord rec;
    rec.solve_ms = ms(c0, c1);
    rec.marginalise_ms = ms(c1, c2);
    rec.covariance_ms = ms(c2, c3);
    rec.t = t;
    rec.sensor_id = sensor;
    rec.wait_s = wait;
    rec.iterations = s.iterations;
    rec.nodes = graph.size();
    rec.accepted = accepted;
    rec.compute_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (records.size() >= kMaxSolveRecords) {
      records.erase(records.begin(), records.begin() + records.size() / 2);  // bounded in a long run
    }
    records.push_back(rec);
    ++record_count;
    status.mode = mode;
  }

  bool processFrontEnd(const SensorMeasurement& input, double wait, std::string* why) {
    const auto t0 = std::chrono::steady_clock::now();
    SensorMeasurement m = input;
    if (options.adaptive.enable_complexity) {  // the geometric-structure cue, per direction
      m.covariance = inflateDegenerateDirection(m.covariance, m.quality, options.chain.max_degeneracy,
                                                options.degenerate_sigma);
    }
    const double ta = m.absolute ? m.t_end : m.t_start;
    if (!m.absolute && !graph.find(ta)) {
      Pose3 anchor;
      if (!graph.poseAt(ta, &anchor) && !node(ta, why)) {
        ++statusOf(m.sensor_id, m.kind).rejected;
        if (why) *why = m.sensor_id + " measurement refused: its start is before the window";
        return false;
      }
    }
    if (!node(m.t_end, why)) {
      ++statusOf(m.sensor_id, m.kind).rejected;
      return false;
    }
    bool ok;
    if (chains.chains(m)) {
      const SensorMeasurement chain = chains.extend(m, [this](double t) {
        Pose3 p;
        return graph.poseAt(t, &p);
      });
      ok = fuse(m, ta, m.t_end, why, &chain);
      chains.close(m.sensor_id, m.t_end, !ok);
    } else {
      ok = fuse(m, ta, m.t_end, why);
    }
    solveAndSlide(m.sensor_id, m.t_end, wait, ok, t0);
    return ok;
  }

  void processPending() {
    while (!pending.empty()) {
      const SensorMeasurement& m = pending.front().first;
      const bool covered = graph.imuUntil() >= m.t_end - options.node_merge_tolerance;
      const bool stale = latest_input - m.t_end > options.max_imu_wait;
      if (!covered && !stale) break;
      const double wait = std::max(0.0, latest_input - pending.front().second);
      std::string why;
      processFrontEnd(m, wait, &why);
      pending.pop_front();
    }
  }

  void updateImuNoise() {
    if (!options.adapt_imu_noise || !options.adaptive.anyAdaptive()) {
      imu_cov_scale = 1.0;
      return;
    }
    const ImuHealth h = imu_filter.health();
    if (h.window_samples < 50 || !(h.rate_hz > 0.0)) return;
    const double sg = options.imu.gyro_noise_density * std::sqrt(h.rate_hz);
    const double sa = options.imu.accel_noise_density * std::sqrt(h.rate_hz);
    const double rg = h.gyro_noise.norm() / std::sqrt(3.0) / sg;
    const double ra = h.accel_noise.norm() / std::sqrt(3.0) / sa;
    imu_cov_scale = std::min(std::max({1.0, rg * rg, ra * ra}), kMaxImuInflation);
    graph.setImuCovarianceScale(imu_cov_scale);
  }
};

SlidingWindowEstimator::SlidingWindowEstimator(const SlidingWindowOptions& options)
    : impl_(std::make_unique<Impl>(options)) {}
SlidingWindowEstimator::~SlidingWindowEstimator() = default;

std::string SlidingWindowEstimator::name() const {
  return impl_->options.adaptive.anyAdaptive() ? "adaptive_fusion" : "static_fusion";
}

const SlidingWindowOptions& SlidingWindowEstimator::options() const { return impl_->options; }
int SlidingWindowEstimator::windowSize() const { return impl_->graph.size(); }
long SlidingWindowEstimator::solveCount() const { return impl_->record_count; }

const std::vector<SolveRecord>& SlidingWindowEstimator::solveRecords() const {
  return impl_->records;
}

void SlidingWindowEstimator::setAdaptiveOptions(const AdaptiveFusionOptions& options) {
  impl_->options.adaptive = options.clamped();
  impl_->assessment.setOptions(impl_->options.adaptive);
  impl_->graph.setOptions(graphOptions(impl_->options));
}

void SlidingWindowEstimator::setInitialState(const NavState& state) { impl_->initialise(state); }

bool SlidingWindowEstimator::hasState() const { return impl_->initialised && !impl_->graph.empty(); }

NavState SlidingWindowEstimator::state() const { return impl_->output; }

Mat6 SlidingWindowEstimator::poseCovariance() const { return impl_->output_cov; }

FusionStatus SlidingWindowEstimator::status() const {
  FusionStatus s = impl_->status;
  for (auto& st : s.sensors) {
    if (st.kind == SensorKind::Imu) {
      st.weight = impl_->options.use_imu ? 1.0 / impl_->imu_cov_scale : 0.0;
      continue;
    }
    impl_->assessment.fillStatus(&st);
    if (!impl_->fused(st.sensor_id)) st.weight = 0.0;
  }
  s.mode = impl_->mode;
  return s;
}

bool SlidingWindowEstimator::addImu(const ImuSample& sample, std::string* why) {
  Impl& d = *impl_;
  SensorStatus& st = d.statusOf("imu", SensorKind::Imu);
  InputVerdict v = checkImuSample(sample, d.options.imu.max_rate, d.options.imu.max_accel);
  if (v == InputVerdict::Ok) v = d.stamps.accept("imu", sample.t);
  if (v != InputVerdict::Ok) {
    ++st.rejected;
    if (why) *why = std::string("imu sample refused: ") + inputVerdictName(v);
    return false;
  }
  const ImuFilterResult f = d.imu_filter.process(sample);
  if (!imuVerdictUsable(f.verdict)) {
    ++st.rejected;
    if (why) *why = std::string("imu sample refused: ") + imuVerdictName(f.verdict);
    return false;
  }
  ++st.accepted;
  st.last_stamp = sample.t;
  d.status.t = std::max(d.status.t, sample.t);
  d.latest_input = std::max(d.latest_input, sample.t);
  if (!d.options.use_imu) return true;
  if (++d.imu_count % kImuNoiseEvery == 0) d.updateImuNoise();
  if (!d.initialised) {
    d.init_buffer.push_back(f.sample);
    if (static_cast<int>(d.init_buffer.size()) >= d.options.init_samples) {
      NavState s;
      const bool at_rest = initialiseAtRest(d.init_buffer, s);
      if (!at_rest) {
        Vec3 acc = Vec3::Zero();
        for (const auto& x : d.init_buffer) acc += x.accel;
        s = NavState();
        s.pose.linear() =
            Eigen::Quaterniond::FromTwoVectors(acc.normalized(), Vec3::UnitZ()).toRotationMatrix();
      }
      s.t = d.init_buffer.back().t;
      d.initialise(s, !at_rest);
      d.graph.addImu(f.sample);
    }
    return true;
  }
  d.graph.addImu(f.sample);
  d.assessment.tick(sample.t);
  d.processPending();
  const GraphNode* newest = d.graph.newest();
  if (newest && d.pending.empty() && sample.t - newest->t >= d.options.imu_node_interval) {
    const auto t0 = std::chrono::steady_clock::now();
    d.node(sample.t, nullptr);
    d.solveAndSlide("imu", sample.t, 0.0, true, t0);
  } else {
    d.updateOutput();
  }
  return true;
}

bool SlidingWindowEstimator::addMeasurement(const SensorMeasurement& m, std::string* why) {
  Impl& d = *impl_;
  SensorStatus& st = d.statusOf(m.sensor_id, m.kind);
  InputVerdict v = checkMeasurement(m);
  if (v == InputVerdict::Ok && m.valid) v = d.stamps.accept("meas/" + m.sensor_id, m.t_end);
  if (v != InputVerdict::Ok) {
    ++st.rejected;
    if (why) *why = m.sensor_id + " measurement refused: " + inputVerdictName(v);
    return false;
  }
  if (d.initialised && std::isfinite(d.latest_input) &&
      m.t_end > d.latest_input + d.options.max_future) {
    ++st.rejected;
    if (why) *why = m.sensor_id + " measurement refused: stamped in the future of the other inputs";
    return false;
  }
  st.last_stamp = m.t_end;
  st.dropouts += m.quality.dropout_count;
  d.status.t = std::max(d.status.t, m.t_end);
  d.latest_input = std::max(d.latest_input, m.t_end);
  if (!d.fused(m.sensor_id)) {
    ++st.accepted;  // counted, not used by this configuration: no health, no say in the mode
    return true;
  }
  d.assessment.ensureSensor(m.sensor_id, m.kind);
  if (!m.valid) {
    // The front-end failed: its figures still tell the weights and the health, and its
    // frame may have moved, so its chain ends.
    d.chains.reset(m.sensor_id);
    AssessmentInput in;
    in.sensor_id = m.sensor_id;
    in.kind = m.kind;
    in.t = m.t_end;
    in.valid = false;
    in.quality = m.quality;
    d.assessment.assess(in, d.mode);
    ++st.rejected;
    if (why) *why = m.sensor_id + " measurement refused: flagged invalid by its front-end";
    return false;
  }
  if (!d.initialised) {
    if (d.options.use_imu) {
      ++st.rejected;
      if (why) *why = m.sensor_id + " measurement refused: waiting for the IMU initialisation";
      return false;
    }
    NavState s;
    s.t = m.absolute ? m.t_end : m.t_start;
    if (m.absolute) s.pose = m.pose;
    d.initialise(s);
  }
  const bool odometry = m.kind == SensorKind::Odometry && !m.absolute;
  if (odometry) {
    OdometryBuffer& buf = d.odometry[m.sensor_id];
    SensorMeasurement scaled = m;
    scaled.covariance *= d.options.odometry_covariance_scale;
    if (!buf.add(scaled)) {
      ++st.rejected;
      if (why) *why = m.sensor_id + " measurement refused: increment does not follow the previous";
      return false;
    }
    const GraphNode* newest = d.graph.newest();
    const bool imu_ready = !d.options.use_imu || d.graph.imuUntil() >= m.t_end;
    if (newest && imu_ready && m.t_end - newest->t >= d.options.odometry_node_interval) {
      const auto t0 = std::chrono::steady_clock::now();
      d.node(m.t_end, nullptr);
      d.solveAndSlide(m.sensor_id, m.t_end, 0.0, true, t0);
    }
    return true;
  }
  if (d.options.use_imu && d.graph.imuUntil() < m.t_end - d.options.node_merge_tolerance) {
    auto pos = std::upper_bound(d.pending.begin(), d.pending.end(), m.t_end,
                                [](double t, const std::pair<SensorMeasurement, double>& p) {
                                  return t < p.first.t_end;
                                });
    d.pending.insert(pos, {m, d.latest_input});
    d.processPending();
    return true;
  }
  return d.processFrontEnd(m, 0.0, why);
}

}  // namespace core
}  // namespace dynamic_fusion_slam
