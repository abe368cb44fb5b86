// Integrals of the static importance density iota = w0 + sum_l omega_l phi_l
// (ImportanceDensity, covgame/game/game.h) over a cell and along an edge,
// about the cell's site p; a private header of the game group, shared by
// EvaluateGame and the derivatives. Exact: closed-form polygon and segment
// moments for w0, the Gaussian machinery (gaussian_moments.h) for the phi_l.
// Derivations in docs/derivations.md, "Static importance density".
#pragma once

#include <Eigen/Core>

#include "covgame/game/game.h"

namespace covgame::internal {

// Over a cell V about p:
struct ImportanceCellIntegrals {
  double m = 0.0;               // \int_V iota
  Vec2 first_p = Vec2::Zero();  // \int_V (q - p) iota
  double m_hat = 0.0;           // \int_V |q - p|^2 iota (its share of H)
};

// `cell` is a convex polygon, either orientation.
ImportanceCellIntegrals ImportanceOverCell(const ImportanceDensity& importance,
                                           const Points& cell,
                                           const Vec2& p);

// Along the segment A -> B (arc length), about p:
struct ImportanceEdgeIntegrals {
  double e0 = 0.0;                               // \int_e iota dl
  Vec2 e1 = Vec2::Zero();                        // \int_e (q - p) iota dl
  Eigen::Matrix2d e2 = Eigen::Matrix2d::Zero();  // \int_e (q - p)(q - p)^T iota dl
};

ImportanceEdgeIntegrals ImportanceAlongEdge(const ImportanceDensity& importance,
                                            const Vec2& a,
                                            const Vec2& b,
                                            const Vec2& p);

// Throws std::invalid_argument for an invalid density: w0 < 0 or not finite,
// sizes that differ, a weight <= 0 or not finite, a centre that is not
// finite, a sigma_l outside [kMinSigmaToDiameter, kMaxSigmaToDiameter] times
// `diameter`.
void CheckImportance(const ImportanceDensity& importance, double diameter);

}  // namespace covgame::internal
