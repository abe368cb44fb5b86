// Moments of the standard normal density psi(z) = exp(-z^2/2) / sqrt(2 pi)
// over an interval, in closed form by regularized incomplete gamma functions:
// the 1-D counterpart of gaussian_moments.h, used by the reduced game
// (game/reduced_game.h, paper Section 4).
#pragma once

namespace covgame {

// Largest moment order k accepted by TruncatedNormalMoment (the tested range).
inline constexpr int kMaxTruncatedMomentOrder = 8;

// The truncated moment of the standard normal density psi (eq. muk):
//
//   mu_k(epsilon) = \int_{-epsilon}^{epsilon} z^k psi(z) dz,
//   psi(z) = exp(-z^2/2) / sqrt(2 pi).
//
// Odd k gives exactly 0. Even k uses
//   mu_k(epsilon) = (k-1)!! P((k+1)/2, epsilon^2/2),
// P the regularized lower incomplete gamma function, which keeps full
// relative accuracy for small epsilon, where the integration-by-parts
// recurrence mu_k = (k-1) mu_{k-2} - 2 epsilon^{k-1} psi(epsilon) (eq. mu)
// cancels catastrophically. Relative error below 1e-14 for epsilon in
// [1e-4, 40] (tests/game/reduced_game_test.cc, against a 100-digit reference).
// Throws std::invalid_argument unless 0 <= k <= kMaxTruncatedMomentOrder and
// epsilon is finite and >= 0.
double TruncatedNormalMoment(int k, double epsilon);

// The standard normal density psi(z) = exp(-z^2/2) / sqrt(2 pi).
double StandardNormalDensity(double z);

// Largest order accepted by StandardNormalIntervalMoment (the reduced game's
// H_ss and dc^s/ds need \int z^4 psi, nothing needs more).
inline constexpr int kMaxIntervalMomentOrder = 4;

// I_k = \int_alpha^beta z^k psi(z) dz for finite alpha <= beta.
// On a one-signed interval it is a difference of lower (P) or upper (Q)
// regularized incomplete gamma functions, whichever has the smaller minuend,
// so the subtraction loses at most log10(minuend / result) digits (none for
// an interval far in one tail); an interval containing 0 is the sum of two
// half intervals, without cancellation.
// Relative error below 1e-14 on intervals up to 38 standard deviations out
// (tests/integrals/interval_moments_test.cc, against 100-digit antiderivatives).
// Throws std::invalid_argument unless 0 <= k <= kMaxIntervalMomentOrder and
// alpha <= beta are finite.
double StandardNormalIntervalMoment(int k, double alpha, double beta);

}  // namespace covgame
