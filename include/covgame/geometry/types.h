// Basic vocabulary types shared by every covgame module.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace covgame {

// A point or vector of the plane, q = (x, y)^T.
using Vec2 = Eigen::Vector2d;
// An ordered list of planar points (agent positions P, adversary positions S,
// polygon vertices).
using Points = std::vector<Vec2>;

}  // namespace covgame
