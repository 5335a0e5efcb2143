/**
 * @file degeneracy_inflation.h
 * @brief The geometric-structure cue applied per direction: a front-end that flags a
 * degenerate translation direction (a LiDAR along a corridor sees nothing move along the
 * axis; its steps there were 0.1 m off with a 1.5 cm sigma at degeneracy 0.6) gets variance
 * added along that direction, so the fusion takes that axis from the other sensors instead of
 * being pulled by a confident wrong answer.
 */
#pragma once

#include "dynamic_fusion_slam/core/types.h"

namespace dynamic_fusion_slam {
namespace core {

/**
 * @p cov (x y z rx ry rz, body frame at t_end) plus sigma^2 * f * d d^T on the translation,
 * d = q.degenerate_direction (body frame, normalised), f = (q.degeneracy - threshold) /
 * (1 - threshold) in [0, 1]. Unchanged when the degeneracy is not above @p threshold, the
 * direction is zero or anything is non-finite. @p sigma [m].
 */
Mat6 inflateDegenerateDirection(const Mat6& cov, const QualityFigures& q, double threshold,
                                double sigma);

}  // namespace core
}  // namespace dynamic_fusion_slam
