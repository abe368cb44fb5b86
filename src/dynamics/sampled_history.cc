#include "covgame/dynamics/sampled_history.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

#include "internal/number_format.h"

namespace covgame {
namespace {

using internal::FormatShortest;

// The interpolant's data: node values and slopes, row k at k * dim.
struct HermiteNodes {
  std::vector<double> t;
  std::vector<double> x;
  std::vector<double> d;
  std::size_t dim = 0;

  void Evaluate(double time, OdeVector& out) const {
    const std::size_t pieces = t.size() - 1;
    // The piece [t_k, t_{k+1}] holding `time`; the end pieces beyond.
    const std::size_t after =
        static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());
    const std::size_t k = std::min(pieces - 1, after == 0 ? 0 : after - 1);
    const double h = t[k + 1] - t[k];
    const double theta = (time - t[k]) / h;
    const double theta2 = theta * theta;
    const double h00 = 2.0 * theta2 * theta - 3.0 * theta2 + 1.0;
    const double h01 = 3.0 * theta2 - 2.0 * theta2 * theta;
    const double h10 = h * theta * (1.0 - theta) * (1.0 - theta);
    const double h11 = -h * theta2 * (1.0 - theta);
    out.resize(dim);
    const double* x0 = &x[k * dim];
    const double* x1 = &x[(k + 1) * dim];
    const double* d0 = &d[k * dim];
    const double* d1 = &d[(k + 1) * dim];
    for (std::size_t i = 0; i < dim; ++i) {
      out[i] = h00 * x0[i] + h01 * x1[i] + h10 * d0[i] + h11 * d1[i];
    }
  }
};

void CheckSamples(const std::vector<double>& t,
                  const std::vector<Eigen::VectorXd>& x,
                  double t0,
                  double reach) {
  if (!std::isfinite(reach) || reach < 0.0) {
    throw std::invalid_argument("history: the reach (largest delay) must be finite and >= 0, got " +
                                FormatShortest(reach));
  }
  if (t.size() != x.size()) {
    throw std::invalid_argument("history: " + std::to_string(t.size()) + " times but " +
                                std::to_string(x.size()) + " states");
  }
  if (t.size() < 2) {
    throw std::invalid_argument("history: needs at least two samples, got " +
                                std::to_string(t.size()));
  }
  const Eigen::Index dim = x.front().size();
  if (dim < 1) throw std::invalid_argument("history: the states are empty");
  for (std::size_t k = 0; k < t.size(); ++k) {
    // Numbered from 1, as the data rows of a file.
    const std::string where =
        "sample " + std::to_string(k + 1) + " (t = " + FormatShortest(t[k]) + ")";
    if (!std::isfinite(t[k]))
      throw std::invalid_argument("history: " + where + ": t is not finite");
    if (k > 0 && !(t[k] > t[k - 1])) {
      throw std::invalid_argument("history: " + where + ": times must increase strictly, the " +
                                  "sample before has t = " + FormatShortest(t[k - 1]));
    }
    if (x[k].size() != dim) {
      throw std::invalid_argument("history: " + where + ": " + std::to_string(x[k].size()) +
                                  " state values, the first sample has " + std::to_string(dim));
    }
    if (!x[k].allFinite()) {
      throw std::invalid_argument("history: " + where + ": a state value is not finite");
    }
  }
  if (!std::isfinite(t0) || t0 > t.back() || t0 - reach < t.front()) {
    throw std::invalid_argument("history: the samples cover t in [" + FormatShortest(t.front()) +
                                ", " + FormatShortest(t.back()) +
                                "]; a start at t0 = " + FormatShortest(t0) + " with delays up to " +
                                FormatShortest(reach) + " needs [t0 - " + FormatShortest(reach) +
                                ", t0]; give a longer history or a later start");
  }
}

}  // namespace

DelayHistory SampledDelayHistory(const std::vector<double>& t,
                                 const std::vector<Eigen::VectorXd>& x,
                                 double t0,
                                 double reach) {
  CheckSamples(t, x, t0, reach);
  auto nodes = std::make_shared<HermiteNodes>();
  const std::size_t K = t.size();
  const std::size_t dim = static_cast<std::size_t>(x.front().size());
  nodes->t = t;
  nodes->dim = dim;
  nodes->x.resize(K * dim);
  nodes->d.resize(K * dim);
  for (std::size_t k = 0; k < K; ++k) {
    std::copy(x[k].data(), x[k].data() + x[k].size(), nodes->x.begin() + k * dim);
  }
  // delta_k, the divided difference on piece k.
  const auto delta = [&](std::size_t k, std::size_t i) {
    return (x[k + 1][static_cast<Eigen::Index>(i)] - x[k][static_cast<Eigen::Index>(i)]) /
           (t[k + 1] - t[k]);
  };
  for (std::size_t i = 0; i < dim; ++i) {
    if (K == 2) {
      nodes->d[i] = nodes->d[dim + i] = delta(0, i);
      continue;
    }
    for (std::size_t k = 1; k + 1 < K; ++k) {
      const double h_before = t[k] - t[k - 1];
      const double h_after = t[k + 1] - t[k];
      nodes->d[k * dim + i] =
          (h_after * delta(k - 1, i) + h_before * delta(k, i)) / (h_before + h_after);
    }
    const double h0 = t[1] - t[0];
    const double h1 = t[2] - t[1];
    nodes->d[i] = delta(0, i) - h0 * (delta(1, i) - delta(0, i)) / (h0 + h1);
    const double hm = t[K - 1] - t[K - 2];
    const double hn = t[K - 2] - t[K - 3];
    nodes->d[(K - 1) * dim + i] =
        delta(K - 2, i) + hm * (delta(K - 2, i) - delta(K - 3, i)) / (hm + hn);
  }
  DelayHistory history;
  history.value = [nodes, t0](double s, OdeVector& out) { nodes->Evaluate(t0 + s, out); };
  for (std::size_t k = 0; k < K && t[k] <= t0; ++k) history.breaks.push_back(t[k] - t0);
  return history;
}

}  // namespace covgame
