/**
 * @file imu_filter.h
 * @brief Input hygiene for raw IMU samples: stamp order, non-finite and absurd values,
 * spike/outlier rejection with a median/MAD gate over a trailing window, debiasing with the
 * estimated biases, and noise/health statistics (running standard deviation, white noise from second
 * differences, sample rate, gaps and bursts).
 *
 * Samples are in the IMU frame (REP-145: angular rate [rad/s], specific force [m/s^2]). The
 * filter is causal: a sample is judged against the samples before it, so it adds no latency.
 * The gate keeps the raw values in its window, so a lasting change of the signal (the robot
 * starts turning) is accepted once it fills half the window, while isolated spikes never are.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

#include <cstdint>
#include <deque>
#include <string>

namespace dynamic_fusion_slam {
namespace core {

/// What happens to a sample the spike gate flags.
enum class SpikeAction : std::uint8_t {
  Replace = 0,  ///< the flagged sensor's triple is replaced by the window median
  Drop = 1,     ///< the sample is dropped
  Flag = 2      ///< passed through unchanged, only counted
};

struct ImuFilterOptions {
  /// Nominal sample period [s]; <= 0: estimated as the median interval of the recent samples.
  double nominal_period = 0.005;
  /// An interval longer than gap_factor * period is a gap (counted, the sample is kept).
  double gap_factor = 2.5;
  /// An interval shorter than burst_factor * period is a burst (counted, the sample is kept).
  double burst_factor = 0.3;
  /// Trailing window of the spike gate [samples], >= 3; 0 disables the gate.
  int spike_window = 15;
  /// Gate threshold in robust standard deviations (1.4826 MAD).
  double spike_mad_k = 8.0;
  /// Smallest deviation flagged, so quantised or quiet signals are not gated on their noise.
  /// The defaults flag 2 of the 8000 samples of EuRoC V1_02 (rotor vibration up to ~5 m/s^2).
  double min_gyro_deviation = 0.5;    ///< [rad/s]
  double min_accel_deviation = 5.0;   ///< [m/s^2]
  /// Gate each axis (true) or the norms |gyro| and |accel| (false).
  bool gate_per_axis = true;
  SpikeAction spike_action = SpikeAction::Replace;
  /// Subtract the biases given to setBiases() from the output.
  bool debias = true;
  /// Window of the health statistics [samples], >= 2.
  int stats_window = 200;
  /// Values above these are absurd and dropped.
  double max_rate = 35.0;    ///< [rad/s]
  double max_accel = 160.0;  ///< [m/s^2]
  /// Empty when valid, otherwise what is wrong.
  std::string validate() const;
};

/// Fate of one sample.
enum class ImuVerdict : std::uint8_t {
  Accepted = 0,
  Replaced = 1,          ///< spike replaced by the median (output usable)
  Flagged = 2,           ///< spike passed through (SpikeAction::Flag)
  DroppedSpike = 3,
  DroppedNonFinite = 4,
  DroppedAbsurd = 5,
  DroppedOutOfOrder = 6,
  DroppedDuplicate = 7
};

/// Short name of a verdict ("accepted", "dropped_spike", ...), for diagnostics keys.
const char* imuVerdictName(ImuVerdict v);

/// True when the verdict gives a usable output sample.
inline bool imuVerdictUsable(ImuVerdict v) {
  return v == ImuVerdict::Accepted || v == ImuVerdict::Replaced || v == ImuVerdict::Flagged;
}

struct ImuFilterResult {
  ImuVerdict verdict = ImuVerdict::Accepted;
  ImuSample sample;          ///< output (debiased if enabled); meaningful when usable
  bool gyro_spike = false;
  bool accel_spike = false;
  bool gap_before = false;   ///< the interval to the previous sample was a gap
  bool burst = false;        ///< the interval to the previous sample was a burst
  double dt = 0.0;           ///< interval to the previous accepted stamp [s] (0 for the first)
};

/// Counters since reset() and statistics over the stats window.
struct ImuHealth {
  std::int64_t total = 0;
  std::int64_t usable = 0;
  std::int64_t spikes = 0;         ///< samples with a gyro or accel spike
  std::int64_t replaced = 0;
  std::int64_t dropped = 0;        ///< every dropped sample (spike, non-finite, absurd, order)
  std::int64_t non_finite = 0;
  std::int64_t absurd = 0;
  std::int64_t out_of_order = 0;   ///< includes duplicates
  std::int64_t gaps = 0;
  std::int64_t bursts = 0;
  double max_interval = 0.0;       ///< longest interval seen [s]
  double last_stamp = -1.0;        ///< [s]
  int window_samples = 0;          ///< samples in the statistics window
  double rate_hz = 0.0;            ///< 1 / median interval over the window (0: unknown)
  Vec3 gyro_mean = Vec3::Zero();   ///< over the window, raw [rad/s]
  Vec3 accel_mean = Vec3::Zero();  ///< [m/s^2]
  Vec3 gyro_std = Vec3::Zero();    ///< per-axis standard deviation (motion + noise) [rad/s]
  Vec3 accel_std = Vec3::Zero();   ///< [m/s^2]
  Vec3 gyro_noise = Vec3::Zero();  ///< per-axis white-noise std from second differences
  Vec3 accel_noise = Vec3::Zero();
};

/// The filter; one per IMU. Not thread-safe.
class ImuFilter {
 public:
  explicit ImuFilter(const ImuFilterOptions& options = ImuFilterOptions());

  /// Biases subtracted from the output when debias is on (e.g. the estimator's latest).
  void setBiases(const Vec3& gyro_bias, const Vec3& accel_bias);

  /// Judges and filters one raw sample.
  ImuFilterResult process(const ImuSample& raw);

  /// Counters and window statistics (O(stats_window)).
  ImuHealth health() const;

  /// Forgets history and counters (biases kept).
  void reset();

  const ImuFilterOptions& options() const { return options_; }

 private:
  double period() const;
  bool gate(const Vec3& x, bool gyro, Vec3* median) const;

  ImuFilterOptions options_;
  Vec3 bg_ = Vec3::Zero();
  Vec3 ba_ = Vec3::Zero();
  std::deque<ImuSample> gate_window_;   ///< raw samples judged so far (trailing)
  std::deque<ImuSample> stats_window_;  ///< usable raw outputs
  std::deque<double> intervals_;        ///< recent intervals [s]
  bool have_last_ = false;
  double last_t_ = 0.0;
  ImuHealth counts_;
};

}  // namespace core
}  // namespace dynamic_fusion_slam
