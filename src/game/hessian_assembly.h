// The Hessian of H as HessianH (covgame/game/derivatives.h) assembles it,
// before it is symmetrised; a private header of the game group, not
// installed. Its off-diagonal agent blocks [H_pp]_ik and [H_pp]_ki come from
// the two copies of the Voronoi edge e_ik, one integrated in V_i and one in
// V_k, so its symmetry checks the edge terms.
#pragma once

#include <Eigen/Core>

#include "covgame/game/game.h"

namespace covgame::internal {

// Same layout, formulas and errors as HessianH.
Eigen::MatrixXd UnsymmetrisedHessianH(const GameParameters& params, const GameState& state);

}  // namespace covgame::internal
