/**
 * @file world_builder.h
 * @brief Procedural worlds from a scenario and its seed: indoor_hall, outdoor_park, corridor.
 *
 * indoor_hall: a closed hall (walls, floor, ceiling) around the path, pillars, shiny racks,
 *   crates, ceiling lights of very different strength (strong lighting gradients).
 * outdoor_park: rolling ground (triangle mesh sampled from the GroundSurface the ground
 *   profile follows), trees (trunk cylinder + spherical crown) including an alley the path
 *   passes through (shadow passage), benches, lamp posts, a few buildings; sun + sky.
 * corridor: a long featureless box corridor along world +x (walls at y = center_y +- 1.5 m,
 *   floor z = 0, ceiling z = 3 m), long enough that the end walls stay beyond LiDAR range:
 *   LiDAR-degenerate along world x (World::degenerateAxis() = +x). Flat posters on the walls
 *   give the camera texture without adding geometry.
 * Loop worlds depend on the seed and the whole loop only (not on the duration); the corridor
 * length follows the driven stretch.
 * Static obstacles keep WorldOptions::clearance from every sampled base position; moving
 * objects (people-sized cylinders, carts) and crowd faults keep 0.8 m.
 */
#pragma once

#include "dynamic_fusion_slam/core/sim/scenario.h"
#include "dynamic_fusion_slam/core/sim/sim_trajectory.h"
#include "dynamic_fusion_slam/core/sim/world.h"

namespace dynamic_fusion_slam {
namespace core {
namespace sim {

/// The ground surface of a scenario (rolling for outdoor_park, flat otherwise).
GroundSurface groundForScenario(const ScenarioOptions& scenario);

/// Fill an empty world (finalizes it). Throws std::logic_error if world is not empty.
void buildWorld(const ScenarioOptions& scenario, const SimTrajectory& trajectory, const GroundSurface& ground,
                World& world);

}  // namespace sim
}  // namespace core
}  // namespace dynamic_fusion_slam
