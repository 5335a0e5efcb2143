#include "dynamic_fusion_slam/core/sim/world_builder.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

namespace {

constexpr std::uint64_t kGroundSalt = 0x9e3779b97f4a7c15ULL;
constexpr std::uint64_t kWorldSalt = 0xbf58476d1ce4e5b9ULL;

/// Everything the builders share.
struct BuildContext {
  const ScenarioOptions& sc;
  const SimTrajectory& traj;
  const GroundSurface& ground;
  World& world;
  std::mt19937_64 rng;
  std::vector<Vec3> path;  ///< base positions over the whole scenario
  Eigen::AlignedBox3d path_box;
  int crowd_person_m = -1;  ///< materials of a crowd fault's people and other movers, set by the builder
  int crowd_other_m = -1;

  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); }

  bool clear(const Eigen::AlignedBox3d& box, double clearance, const std::vector<Vec3>& pts) const {
    for (const Vec3& p : pts)
      if (box.exteriorDistance(p) < clearance) return false;
    return true;
  }
  bool clear(const Eigen::AlignedBox3d& box, double clearance) const { return clear(box, clearance, path); }

  int material(TextureStyle style, double tile, double mean, double contrast, double reflectivity,
               double specular = 0.0, int shininess_log2 = 4, bool shadow = false) {
    Material m;
    m.texture = world.addTexture(Texture::generate(style, tile, mean, contrast, rng));
    m.reflectivity = reflectivity;
    m.specular = specular;
    m.shininess_log2 = shininess_log2;
    m.receives_shadow = shadow;
    return world.addMaterial(m);
  }
};

void addRoom(BuildContext& c, double x0, double x1, double y0, double y1, double h, int floor_m, int wall_m,
             int ceil_m) {
  const double Lx = x1 - x0, Ly = y1 - y0;
  World& w = c.world;
  w.addPrimitive(Primitive::quad(Vec3(x0, y0, 0), Vec3(Lx, 0, 0), Vec3(0, Ly, 0), floor_m));
  w.addPrimitive(Primitive::quad(Vec3(x0, y0, h), Vec3(0, Ly, 0), Vec3(Lx, 0, 0), ceil_m));
  w.addPrimitive(Primitive::quad(Vec3(x0, y0, 0), Vec3(0, 0, h), Vec3(Lx, 0, 0), wall_m));   // y = y0
  w.addPrimitive(Primitive::quad(Vec3(x0, y1, 0), Vec3(Lx, 0, 0), Vec3(0, 0, h), wall_m));   // y = y1
  w.addPrimitive(Primitive::quad(Vec3(x0, y0, 0), Vec3(0, Ly, 0), Vec3(0, 0, h), wall_m));   // x = x0
  w.addPrimitive(Primitive::quad(Vec3(x1, y0, 0), Vec3(0, 0, h), Vec3(0, Ly, 0), wall_m));   // x = x1
}

/// Try to place `count` boxes at random positions inside the rectangle.
void scatterBoxes(BuildContext& c, int count, double x0, double x1, double y0, double y1, const Vec3& half_min,
                  const Vec3& half_max, int material, bool axis_yaw) {
  for (int k = 0, tries = 0; k < count && tries < 40 * count; ++tries) {
    const Vec3 half(c.uniform(half_min.x(), half_max.x()), c.uniform(half_min.y(), half_max.y()),
                    c.uniform(half_min.z(), half_max.z()));
    const double x = c.uniform(x0, x1), y = c.uniform(y0, y1);
    const double yaw = axis_yaw ? (c.uniform(0, 1) < 0.5 ? 0.0 : M_PI / 2) : c.uniform(-M_PI, M_PI);
    const double z = c.ground.height(x, y) + half.z() - 0.05;
    const Primitive p = Primitive::box(Vec3(x, y, z), half, yaw, material);
    if (!c.clear(p.bounds(), c.sc.world.clearance)) continue;
    c.world.addPrimitive(p);
    ++k;
  }
}

/// Moving people / carts near the path, active in [t_from, t_to); clear of the path samples
/// of that window by 0.8 m.
void addMovers(BuildContext& c, int count, double t_from, double t_to, int person_m, int cart_m, bool crowd) {
  const double t0 = std::max(0.0, std::isfinite(t_from) ? t_from - 1.0 : 0.0);
  const double t1 = std::isfinite(t_to) ? t_to + 1.0 : c.sc.duration;
  const std::vector<Vec3> window = c.traj.samplePositions(t0, std::max(t0, std::min(t1, c.sc.duration + 1.0)), 0.2);
  const double speed = std::max(0.2, c.sc.world.moving_speed);
  for (int k = 0, tries = 0; k < count && tries < 60 * count; ++tries) {
    // Anchor near a path point of the window.
    const Vec3 anchor = window[static_cast<std::size_t>(c.uniform(0, 1) * (window.size() - 1))];
    const double ang = c.uniform(-M_PI, M_PI), dist = c.uniform(crowd ? 2.0 : 3.0, crowd ? 6.0 : 9.0);
    const Vec3 a(anchor.x() + dist * std::cos(ang), anchor.y() + dist * std::sin(ang), 0.0);
    const double dir = c.uniform(-M_PI, M_PI), len = c.uniform(2.0, 6.0);
    const Vec3 b = a + len * Vec3(std::cos(dir), std::sin(dir), 0.0);
    const bool person = crowd || c.uniform(0, 1) < 0.6;
    Primitive shape = person ? Primitive::cylinder(Vec3(0, 0, 0), c.uniform(0.2, 0.3), c.uniform(1.55, 1.9), person_m)
                             : Primitive::box(Vec3(0, 0, 0.45), Vec3(0.4, 0.3, 0.45), c.uniform(-M_PI, M_PI), cart_m);
    bool ok = true;
    for (int s = 0; s <= 10 && ok; ++s) {
      const Vec3 q = a + (b - a) * (s / 10.0);
      const Primitive moved = shape.translated(Vec3(q.x(), q.y(), c.ground.height(q.x(), q.y()) - 0.02));
      ok = c.clear(moved.bounds(), 0.8, window) && c.path_box.exteriorDistance(q) < 30.0;
    }
    if (!ok) continue;
    // Inside the static geometry? Reject if a vertical ray from above hits something higher.
    MovingObject m;
    const double zg = c.ground.height(a.x(), a.y()) - 0.02;
    m.shape = shape.translated(Vec3(0, 0, zg));
    m.a = a;
    m.b = Vec3(b.x(), b.y(), c.ground.height(b.x(), b.y()) - zg - 0.02);
    m.period = 2.0 * len / (speed * c.uniform(0.7, 1.3));
    m.phase = c.uniform(0, 2 * M_PI);
    m.t_from = t_from;
    m.t_to = t_to;
    c.world.addMovingObject(m);
    ++k;
  }
}

void buildIndoorHall(BuildContext& c) {
  const double margin = 6.0;
  const double x0 = std::min(c.path_box.min().x() - margin, -15.0), x1 = std::max(c.path_box.max().x() + margin, 15.0);
  const double y0 = std::min(c.path_box.min().y() - margin, -10.0), y1 = std::max(c.path_box.max().y() + margin, 10.0);
  const double H = 6.0;
  const int floor_m = c.material(TextureStyle::Noise, 2.0, 0.45, 0.7, 0.3, 0.45, 5);
  const int wall_m = c.material(TextureStyle::Bricks, 3.0, 0.55, 0.8, 0.6);
  const int ceil_m = c.material(TextureStyle::Blobs, 4.0, 0.6, 0.5, 0.5);
  const int pillar_m = c.material(TextureStyle::Blobs, 1.5, 0.5, 0.9, 0.5, 0.1);
  const int rack_m = c.material(TextureStyle::Poster, 2.0, 0.45, 1.0, 0.9, 0.8, 6);
  const int crate_m = c.material(TextureStyle::Blobs, 1.0, 0.5, 1.0, 0.5);
  const int person_m = c.material(TextureStyle::Noise, 1.0, 0.35, 0.8, 0.4);
  const int cart_m = c.material(TextureStyle::Bricks, 1.0, 0.5, 0.9, 0.8, 0.5, 5);
  addRoom(c, x0, x1, y0, y1, H, floor_m, wall_m, ceil_m);
  // Pillars on an 8 m grid.
  for (double x = x0 + 4.0; x < x1 - 2.0; x += 8.0)
    for (double y = y0 + 4.0; y < y1 - 2.0; y += 8.0) {
      const Primitive p = Primitive::box(Vec3(x, y, H / 2), Vec3(0.3, 0.3, H / 2), 0.0, pillar_m);
      if (c.clear(p.bounds(), c.sc.world.clearance)) c.world.addPrimitive(p);
    }
  const double area = (x1 - x0) * (y1 - y0);
  scatterBoxes(c, static_cast<int>(area / 60.0), x0 + 1, x1 - 1, y0 + 1, y1 - 1, Vec3(1.0, 0.35, 1.0),
               Vec3(1.6, 0.5, 1.4), rack_m, true);
  scatterBoxes(c, static_cast<int>(area / 30.0), x0 + 1, x1 - 1, y0 + 1, y1 - 1, Vec3(0.2, 0.2, 0.2),
               Vec3(0.6, 0.6, 0.6), crate_m, false);
  addMovers(c, c.sc.world.moving_objects, -std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity(), person_m, cart_m, false);
  c.crowd_person_m = person_m;
  c.crowd_other_m = cart_m;
  // Lights: a strong bank near x0, weak ones elsewhere, and a bright "window" on wall y1.
  Lighting& L = c.world.lighting();
  L.ambient = 0.12;
  L.sky = -1.0;
  for (double x = x0 + 5.0; x < x1; x += 10.0)
    for (double y = y0 + 5.0; y < y1; y += 10.0) {
      const double strength = 0.25 + 1.6 * std::pow((x1 - x) / (x1 - x0), 2.0) * c.uniform(0.6, 1.2);
      L.lights.push_back({Vec3(x, y, H - 0.3), strength, 7.0});
    }
  L.lights.push_back({Vec3(0.5 * (x0 + x1), y1 - 0.5, 3.0), 2.5, 4.0});
  c.world.setDescription("indoor_hall " + std::to_string(x1 - x0) + " x " + std::to_string(y1 - y0) + " x 6 m");
}

void buildOutdoorPark(BuildContext& c) {
  const double margin = 30.0, cell = 4.0;
  const double x0 = std::floor((c.path_box.min().x() - margin) / cell) * cell;
  const double y0 = std::floor((c.path_box.min().y() - margin) / cell) * cell;
  const int nx = static_cast<int>(std::ceil((c.path_box.max().x() + margin - x0) / cell));
  const int ny = static_cast<int>(std::ceil((c.path_box.max().y() + margin - y0) / cell));
  const int ground_m = c.material(TextureStyle::Noise, 3.0, 0.4, 0.9, 0.25, 0.0, 4, true);
  const int bark_m = c.material(TextureStyle::Bricks, 1.0, 0.3, 0.8, 0.4);
  const int crown_m = c.material(TextureStyle::Blobs, 2.0, 0.3, 1.0, 0.3);
  const int bench_m = c.material(TextureStyle::Bricks, 1.5, 0.55, 0.9, 0.6, 0.2);
  const int building_m = c.material(TextureStyle::Bricks, 4.0, 0.6, 0.8, 0.7, 0.3, 5);
  const int post_m = c.material(TextureStyle::Smooth, 1.0, 0.3, 0.5, 0.9, 0.7, 6);
  const int person_m = c.material(TextureStyle::Noise, 1.0, 0.35, 0.8, 0.4);
  auto vtx = [&](int i, int j) {
    const double x = x0 + i * cell, y = y0 + j * cell;
    return Vec3(x, y, c.ground.height(x, y));
  };
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j) {
      c.world.addPrimitive(Primitive::triangle(vtx(i, j), vtx(i + 1, j), vtx(i + 1, j + 1), ground_m));
      c.world.addPrimitive(Primitive::triangle(vtx(i, j), vtx(i + 1, j + 1), vtx(i, j + 1), ground_m));
    }
  const double x1 = x0 + nx * cell, y1 = y0 + ny * cell;
  auto addTree = [&](double x, double y, double clearance) {
    const double zg = c.ground.height(x, y);
    const double h = c.uniform(2.8, 4.0), r = c.uniform(0.15, 0.3), cr = c.uniform(1.3, 2.3);
    const Primitive trunk = Primitive::cylinder(Vec3(x, y, zg - 0.2), r, h + 0.2 + 0.3 * cr, bark_m);
    const Primitive crown = Primitive::sphere(Vec3(x, y, zg + h + 0.6 * cr), cr, crown_m);
    if (!c.clear(trunk.bounds(), clearance) || !c.clear(crown.bounds(), 0.9)) return false;
    c.world.addPrimitive(trunk);
    c.world.addPrimitive(crown);
    return true;
  };
  // An alley of trees along a stretch of the path: a shadow passage.
  const double alley_t0 = 0.15 * (std::isfinite(c.traj.period()) ? c.traj.period() : c.sc.duration);
  for (double t = alley_t0; t < alley_t0 + 12.0; t += 3.0) {
    const TrajectoryState s = c.traj.state(t);
    const Vec3 p = s.T_world_base.translation();
    const Vec3 side = s.T_world_base.linear().col(1);
    for (double sgn : {-1.0, 1.0}) {
      const double off = c.uniform(2.0, 2.6);
      addTree(p.x() + sgn * off * side.x(), p.y() + sgn * off * side.y(), c.sc.world.clearance);
    }
  }
  const double area = (x1 - x0) * (y1 - y0);
  for (int k = 0, n = static_cast<int>(area / 120.0), tries = 0; k < n && tries < 20 * n; ++tries)
    if (addTree(c.uniform(x0 + 2, x1 - 2), c.uniform(y0 + 2, y1 - 2), c.sc.world.clearance + 0.5)) ++k;
  scatterBoxes(c, static_cast<int>(area / 400.0), x0 + 2, x1 - 2, y0 + 2, y1 - 2, Vec3(0.7, 0.2, 0.22),
               Vec3(0.9, 0.25, 0.25), bench_m, false);
  for (int k = 0, tries = 0; k < static_cast<int>(area / 500.0) && tries < 400; ++tries) {
    const double x = c.uniform(x0 + 2, x1 - 2), y = c.uniform(y0 + 2, y1 - 2);
    const Primitive post = Primitive::cylinder(Vec3(x, y, c.ground.height(x, y) - 0.2), 0.07, 4.2, post_m);
    if (!c.clear(post.bounds(), c.sc.world.clearance)) continue;
    c.world.addPrimitive(post);
    ++k;
  }
  // Sparse structure: a few buildings near the border.
  for (int k = 0, tries = 0; k < 5 && tries < 200; ++tries) {
    const bool along_x = c.uniform(0, 1) < 0.5;
    const double x = along_x ? c.uniform(x0 + 8, x1 - 8) : (c.uniform(0, 1) < 0.5 ? x0 + 8 : x1 - 8);
    const double y = along_x ? (c.uniform(0, 1) < 0.5 ? y0 + 8 : y1 - 8) : c.uniform(y0 + 8, y1 - 8);
    const Vec3 half(c.uniform(3, 6), c.uniform(2.5, 4), c.uniform(3, 6));
    const Primitive b = Primitive::box(Vec3(x, y, c.ground.height(x, y) + half.z() - 0.5), half, c.uniform(-0.3, 0.3),
                                       building_m);
    if (!c.clear(b.bounds(), c.sc.world.clearance + 2.0)) continue;
    c.world.addPrimitive(b);
    ++k;
  }
  addMovers(c, c.sc.world.moving_objects, -std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity(), person_m, bench_m, false);
  c.crowd_person_m = person_m;
  c.crowd_other_m = bench_m;
  Lighting& L = c.world.lighting();
  L.ambient = 0.35;
  L.sun_intensity = 0.85;
  L.sun_direction = Vec3(0.45, 0.3, 0.84).normalized();
  L.sky = 0.9;
  c.world.setDescription("outdoor_park " + std::to_string(x1 - x0) + " x " + std::to_string(y1 - y0) + " m");
}

void buildCorridor(BuildContext& c) {
  const double half_w = 1.5, H = 3.0;
  const double range = c.sc.lidar.max_range + 20.0;
  const double x0 = c.path_box.min().x() - range, x1 = c.path_box.max().x() + range;
  const double yc = c.sc.trajectory.center_y;
  const int floor_m = c.material(TextureStyle::Noise, 2.0, 0.45, 0.35, 0.3, 0.3, 5);
  const int wall_m = c.material(TextureStyle::Smooth, 4.0, 0.65, 0.6, 0.6);
  const int ceil_m = c.material(TextureStyle::Smooth, 4.0, 0.7, 0.4, 0.5);
  const int poster_m = c.material(TextureStyle::Poster, 1.0, 0.5, 1.2, 0.6);
  addRoom(c, x0, x1, yc - half_w, yc + half_w, H, floor_m, wall_m, ceil_m);
  // Posters 1 mm off the walls: visual texture without LiDAR geometry.
  for (double x = x0 + 3.0; x < x1 - 3.0; x += c.uniform(4.0, 9.0)) {
    const double w = c.uniform(0.6, 1.2), h = c.uniform(0.6, 1.0), z = c.uniform(0.8, 1.4);
    if (c.uniform(0, 1) < 0.5)
      c.world.addPrimitive(Primitive::quad(Vec3(x, yc - half_w + 0.001, z), Vec3(0, 0, h), Vec3(w, 0, 0), poster_m));
    else
      c.world.addPrimitive(Primitive::quad(Vec3(x, yc + half_w - 0.001, z), Vec3(w, 0, 0), Vec3(0, 0, h), poster_m));
  }
  const int person_m = c.material(TextureStyle::Noise, 1.0, 0.35, 0.8, 0.4);
  addMovers(c, c.sc.world.moving_objects, -std::numeric_limits<double>::infinity(),
            std::numeric_limits<double>::infinity(), person_m, person_m, false);
  c.crowd_person_m = person_m;
  c.crowd_other_m = person_m;
  Lighting& L = c.world.lighting();
  L.ambient = 0.2;
  for (double x = x0 + 2.5; x < x1; x += 5.0) L.lights.push_back({Vec3(x, yc, H - 0.1), 0.9, 2.5});
  c.world.setDegenerateAxis(Vec3::UnitX());
  c.world.setDescription("corridor along world x, " + std::to_string(x1 - x0) + " m long, 3 m wide");
}

/// A crowd fault's people, drawn last from the world's random stream: the same scenario without
/// its faults (a control run) then has the same world, lights included, and only lacks the crowd.
void addCrowds(BuildContext& c) {
  for (const FaultSpec& f : c.sc.faults)
    if (f.kind == FaultKind::Crowd)
      addMovers(c, static_cast<int>(f.magnitude), f.start, f.end, c.crowd_person_m, c.crowd_other_m, true);
}

}  // namespace

GroundSurface groundForScenario(const ScenarioOptions& sc) {
  if (sc.world.type == WorldType::OutdoorPark) return GroundSurface::rolling(0.6, sc.seed ^ kGroundSalt);
  return GroundSurface();
}

void buildWorld(const ScenarioOptions& sc, const SimTrajectory& traj, const GroundSurface& ground, World& world) {
  if (!world.primitives().empty()) throw std::logic_error("buildWorld: world is not empty");
  BuildContext c{sc, traj, ground, world, std::mt19937_64(sc.seed ^ kWorldSalt), {}, {}};
  // A loop's world depends on the whole loop, not on the duration (so --duration keeps the
  // world); a line's world covers the driven stretch.
  const double span = std::isfinite(traj.period()) ? traj.period() : sc.duration;
  c.path = traj.samplePositions(0.0, span, 0.25);
  for (const Vec3& p : c.path) c.path_box.extend(p);
  switch (sc.world.type) {
    case WorldType::IndoorHall: buildIndoorHall(c); break;
    case WorldType::OutdoorPark: buildOutdoorPark(c); break;
    case WorldType::Corridor: buildCorridor(c); break;
  }
  addCrowds(c);
  world.finalize();
  if (world.lighting().sun_intensity > 0.0)
    world.computeShadowMap(c.path_box.min().x() - 25.0, c.path_box.max().x() + 25.0, c.path_box.min().y() - 25.0,
                           c.path_box.max().y() + 25.0, 0.15);
}

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
