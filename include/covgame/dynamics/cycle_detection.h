// Limit-cycle detection on a sampled trajectory: a Poincare section on one
// state coordinate and the convergence of its return map.
//
// Section. Sigma = {x : x_c = L}, crossed upwards (x_c increasing). The
// coordinate c is chosen (or given) over the tail of the trajectory (after
// the first transient_fraction of the samples) and L is the mean of x_c over
// that tail, so the section cuts any orbit that oscillates in x_c. Crossings
// are collected over the whole record; the test below uses only the last
// few. Crossing times tau_k are refined by cubic (4-point
// Lagrange) interpolation of the samples around the sign change, and the
// return point X_k = x(tau_k) and H(tau_k) by the same interpolation. On the
// dense-output samples of Simulate (4th-order continuous extension, spacing
// output_dt) the refinement error in tau_k is O(output_dt^4).
//
// Return map. An orbit of multiplicity m (m upward crossings per period, m =
// 1 for a simple cycle, m = 2 after a period doubling or for a waveform that
// crosses the mean twice) is confirmed when, for each of the last
// `confirm_returns` crossings k,
//     ||X_k - X_{k-m}||_inf <= return_tol * D,
//     |T_k - T_{k-1}|       <= period_rtol * T_k,   T_k = tau_k - tau_{k-m},
// with D the largest peak-to-peak range of a coordinate over the samples the
// test spans (from tau_{k-1-m} of the earliest tested k to the end: the
// orbit's size). The state must have at least two coordinates for the
// return-point test to mean anything (in 1-D, X_k = L always). The smallest such m
// in 1..max_multiplicity is reported. An orbit whose largest range is below min_range (units of x)
// is an equilibrium, never a cycle. A slowly decaying oscillation whose amplitude changes by less
// than return_tol * D per period is indistinguishable from a cycle at that tolerance: tighten
// return_tol near a Hopf point.
//
// Reference: the return-map view of periodic orbits, J. Guckenheimer,
// P. Holmes, Nonlinear Oscillations, Dynamical Systems, and Bifurcations of
// Vector Fields, Sec. 1.5 (Poincare maps).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

namespace covgame {

struct CycleDetectorOptions {
  // Section coordinate (index into the flat state). -1: the coordinate with
  // the largest peak-to-peak range over the analysed tail.
  int coordinate = -1;
  // Return-point agreement, relative to the orbit's size D (see above).
  // 1e-4: ten times the return-point scatter on the paper's 3v3 gamma = 1
  // cycle with cubic refinement at output_dt = 0.5 (6e-6 D). Linear
  // interpolation would not do: its error there is 2e-4 .. 7e-4 D, varying
  // with the phase of the sample grid.
  double return_tol = 1e-4;
  // Relative agreement of successive periods.
  double period_rtol = 1e-4;
  // Consecutive crossings that must satisfy both tests.
  int confirm_returns = 3;
  // Largest multiplicity m tried (period doublings up to 8 crossings).
  int max_multiplicity = 8;
  // An orbit smaller than this (units of x) is an equilibrium, not a cycle.
  double min_range = 1e-6;
  // Fraction of the samples, from the start, ignored when choosing the
  // section coordinate and level.
  double transient_fraction = 0.5;
};

// A periodic orbit confirmed on a sampled trajectory by the return-map test
// above (as opposed to PeriodicOrbitSolution, analysis/periodic_orbit.h, the
// orbit solved for by shooting; a DetectedCycle's section_point and period
// are a good start for it).
struct DetectedCycle {
  double period = 0.0;            // T = tau_k - tau_{k-m} at the last crossing
  int multiplicity = 1;           // m: section crossings per period
  int coordinate = 0;             // section coordinate c
  double level = 0.0;             // section level L
  double t_section = 0.0;         // tau_k, time of the last crossing used
  Eigen::VectorXd section_point;  // X_k
  // Half the peak-to-peak range of each coordinate over the last period
  // [tau_{k-m}, tau_k] (extrema refined by parabolic interpolation).
  Eigen::VectorXd amplitude;
  double H_min = 0.0;  // min and max of H over the last period
  double H_max = 0.0;
  double return_residual = 0.0;  // ||X_k - X_{k-m}||_inf / D at the last crossing
  double period_residual = 0.0;  // |T_k - T_{k-1}| / T_k at the last crossing
  int crossings = 0;             // upward crossings found in the record
};

// Batch analysis of samples (t increasing, all x of one size). Returns the orbit, or
// nullopt when no cycle is confirmed. Throws std::invalid_argument when the
// sizes disagree, t is not increasing, or `coordinate` is out of range.
std::optional<DetectedCycle> DetectCycle(const std::vector<double>& t,
                                         const std::vector<Eigen::VectorXd>& x,
                                         const std::vector<double>& H,
                                         const CycleDetectorOptions& options = {});

// On-line detector for Simulate: Add() each sample as it is produced; it
// returns true once a cycle is confirmed (and keeps returning true).
// Every kCheckInterval samples it runs DetectCycle on the stored history,
// which keeps at most the last 2 kMaxWindowSamples samples, so a run costs
// O(samples * window / kCheckInterval) operations.
class CycleDetector {
 public:
  // Samples between two analyses; also the delay, in samples, between the
  // confirming crossing and its detection (at most).
  static constexpr int kCheckInterval = 16;
  static constexpr int kMaxWindowSamples = 8192;

  explicit CycleDetector(const CycleDetectorOptions& options = {});

  bool Add(double t, const Eigen::VectorXd& x, double H);
  const std::optional<DetectedCycle>& orbit() const { return orbit_; }

 private:
  CycleDetectorOptions options_;
  std::vector<double> t_;
  std::vector<Eigen::VectorXd> x_;
  std::vector<double> H_;
  long added_ = 0;
  std::optional<DetectedCycle> orbit_;
};

}  // namespace covgame
