#include "dynamic_fusion_slam/core/sim/sim_trajectory.h"

#include <cmath>
#include <limits>
#include <random>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

double SinusoidSum::derivative(double t, int order) const {
  double v = 0.0;
  if (order == 0) v = offset + slope * t;
  else if (order == 1) v = slope;
  for (const Sinusoid& s : terms) {
    const double arg = s.omega * t + s.phase;
    const double w = s.omega;
    switch (order) {
      case 0: v += s.amplitude * std::sin(arg); break;
      case 1: v += s.amplitude * w * std::cos(arg); break;
      case 2: v -= s.amplitude * w * w * std::sin(arg); break;
      default: v -= s.amplitude * w * w * w * std::cos(arg); break;
    }
  }
  return v;
}

GroundSurface GroundSurface::rolling(double amplitude, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<Wave> waves;
  const double share[3] = {0.5, 0.3, 0.2};
  for (int k = 0; k < 3; ++k) {
    const double lambda = 25.0 + 35.0 * U(rng);
    const double dir = 2.0 * M_PI * U(rng);
    Wave w;
    w.amplitude = amplitude * share[k];
    w.kx = 2.0 * M_PI / lambda * std::cos(dir);
    w.ky = 2.0 * M_PI / lambda * std::sin(dir);
    w.phase = 2.0 * M_PI * U(rng);
    waves.push_back(w);
  }
  return GroundSurface(waves);
}

double GroundSurface::height(double x, double y) const {
  double h = 0.0;
  for (const Wave& w : waves_) h += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
  return h;
}

Eigen::Vector2d GroundSurface::gradient(double x, double y) const {
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  for (const Wave& w : waves_) g += w.amplitude * std::cos(w.kx * x + w.ky * y + w.phase) * Eigen::Vector2d(w.kx, w.ky);
  return g;
}

Eigen::Matrix2d GroundSurface::hessian(double x, double y) const {
  Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
  for (const Wave& w : waves_) {
    const Eigen::Vector2d k(w.kx, w.ky);
    H -= w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase) * k * k.transpose();
  }
  return H;
}

SimTrajectory::SimTrajectory(const TrajectoryOptions& o, const GroundSurface& ground, std::uint64_t seed)
    : options_(o), ground_(ground) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 2.0 * M_PI);
  const bool handheld = o.profile == TrajectoryProfile::Handheld;
  const double wob = o.wobble;
  if (o.shape == TrajectoryShape::Loop) {
    // Ramanujan's ellipse perimeter gives the angular rate for the requested mean speed.
    const double a = o.radius_x, b = o.radius_y;
    const double h = (a - b) * (a - b) / ((a + b) * (a + b));
    const double perimeter = M_PI * (a + b) * (1.0 + 3.0 * h / (10.0 + std::sqrt(4.0 - 3.0 * h)));
    period_ = perimeter / o.speed;
    const double w = 2.0 * M_PI / period_;
    const double phi0 = U(rng);
    x_.offset = o.center_x;
    x_.terms.push_back({a, w, phi0 + M_PI / 2.0});  // a cos(w t + phi0)
    y_.offset = o.center_y;
    y_.terms.push_back({b, w, phi0});               // b sin(w t + phi0)
    const double rmin = std::min(a, b);
    const double amp = (handheld ? 0.05 : 0.03) * rmin * wob;
    for (int m : {2, 3}) {
      x_.terms.push_back({amp / m, m * w, U(rng)});
      y_.terms.push_back({amp / m, m * w, U(rng)});
    }
  } else {
    period_ = std::numeric_limits<double>::infinity();
    x_.offset = o.start_x;
    x_.slope = o.speed;
    const double w1 = 2.0 * M_PI / 13.0;
    x_.terms.push_back({0.12 * o.speed / w1 * wob, w1, U(rng)});
    y_.offset = o.center_y;
    y_.terms.push_back({0.20 * wob, 2.0 * M_PI / 17.0, U(rng)});
    y_.terms.push_back({0.10 * wob, 2.0 * M_PI / 7.0, U(rng)});
  }
  if (handheld) {
    z_.terms.push_back({0.02 * wob, 2.0 * M_PI * 1.8, U(rng)});   // walking bob
    z_.terms.push_back({0.10 * wob, 2.0 * M_PI * 0.1, U(rng)});
    const double A = o.attitude_amplitude;
    roll_.terms.push_back({0.6 * A, 2.0 * M_PI * 0.29, U(rng)});
    roll_.terms.push_back({0.02 * wob, 2.0 * M_PI * 1.8, U(rng)});
    pitch_.terms.push_back({0.5 * A, 2.0 * M_PI * 0.13, U(rng)});
    pitch_.terms.push_back({0.3 * A, 2.0 * M_PI * 0.41, U(rng)});
    pitch_.terms.push_back({0.02 * wob, 2.0 * M_PI * 0.9, U(rng)});
    yaw_offset_.terms.push_back({0.8 * A, 2.0 * M_PI * 0.17, U(rng)});
    yaw_offset_.terms.push_back({0.3 * A, 2.0 * M_PI * 0.43, U(rng)});
  } else {
    z_.terms.push_back({0.003 * wob, 2.0 * M_PI * 2.3, U(rng)});
    roll_.terms.push_back({0.01 * wob, 2.0 * M_PI * 0.7, U(rng)});
    roll_.terms.push_back({0.004 * wob, 2.0 * M_PI * 3.1, U(rng)});
    pitch_.terms.push_back({0.012 * wob, 2.0 * M_PI * 0.5, U(rng)});
    pitch_.terms.push_back({0.004 * wob, 2.0 * M_PI * 2.7, U(rng)});
  }
  z_.offset = o.height;
}

TrajectoryState SimTrajectory::state(double t) const {
  TrajectoryState s;
  s.t = t;
  // Horizontal position and derivatives.
  const double x = x_.derivative(t, 0), vx = x_.derivative(t, 1), ax = x_.derivative(t, 2), jx = x_.derivative(t, 3);
  const double y = y_.derivative(t, 0), vy = y_.derivative(t, 1), ay = y_.derivative(t, 2), jy = y_.derivative(t, 3);
  // Height: ground following plus the z channel.
  const Eigen::Vector2d v2(vx, vy), a2(ax, ay);
  double z = z_.derivative(t, 0), vz = z_.derivative(t, 1), az = z_.derivative(t, 2);
  if (!ground_.flat()) {
    const Eigen::Vector2d g = ground_.gradient(x, y);
    const Eigen::Matrix2d H = ground_.hessian(x, y);
    z += ground_.height(x, y);
    vz += g.dot(v2);
    az += v2.dot(H * v2) + g.dot(a2);
  }
  // Heading = atan2(vy, vx) and its exact derivatives.
  const double D = vx * vx + vy * vy;
  const double N = vx * ay - vy * ax;
  const double dN = vx * jy - vy * jx;
  const double dD = 2.0 * (vx * ax + vy * ay);
  const double D_safe = std::max(D, 1e-12);
  const double psi = std::atan2(vy, vx) + yaw_offset_.derivative(t, 0);
  const double dpsi = N / D_safe + yaw_offset_.derivative(t, 1);
  const double ddpsi = (dN * D - N * dD) / (D_safe * D_safe) + yaw_offset_.derivative(t, 2);
  const double th = pitch_.derivative(t, 0), dth = pitch_.derivative(t, 1), ddth = pitch_.derivative(t, 2);
  const double ph = roll_.derivative(t, 0), dph = roll_.derivative(t, 1), ddph = roll_.derivative(t, 2);

  s.T_world_base.setIdentity();
  s.T_world_base.linear() = (Eigen::AngleAxisd(psi, Vec3::UnitZ()) * Eigen::AngleAxisd(th, Vec3::UnitY()) *
                             Eigen::AngleAxisd(ph, Vec3::UnitX()))
                                .toRotationMatrix();
  s.T_world_base.translation() = Vec3(x, y, z);
  s.velocity = Vec3(vx, vy, vz);
  s.acceleration = Vec3(ax, ay, az);
  const double sth = std::sin(th), cth = std::cos(th), sph = std::sin(ph), cph = std::cos(ph);
  // Body rates of R = Rz(psi) Ry(th) Rx(ph).
  s.angular_velocity = Vec3(dph - dpsi * sth, dth * cph + dpsi * cth * sph, -dth * sph + dpsi * cth * cph);
  s.angular_acceleration =
      Vec3(ddph - ddpsi * sth - dpsi * dth * cth,
           ddth * cph - dth * dph * sph + ddpsi * cth * sph - dpsi * dth * sth * sph + dpsi * dph * cth * cph,
           -ddth * sph - dth * dph * cph + ddpsi * cth * cph - dpsi * dth * sth * cph - dpsi * dph * cth * sph);
  return s;
}

std::vector<Vec3> SimTrajectory::samplePositions(double t0, double t1, double dt) const {
  std::vector<Vec3> out;
  if (!(dt > 0.0) || !(t1 >= t0)) return out;
  const std::size_t n = static_cast<std::size_t>(std::floor((t1 - t0) / dt)) + 1;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) out.push_back(state(t0 + k * dt).T_world_base.translation());
  return out;
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
