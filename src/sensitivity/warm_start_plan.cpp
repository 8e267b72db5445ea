// Which run a row of a design warm-starts from: fixed from the design alone
// (warm_samples.hpp), so that the outputs do not depend on thread timing.
#include <algorithm>
#include <limits>

#include "ancfit/sensitivity/warm_samples.hpp"

namespace ancfit {

WarmStartPlan plan_warm_starts(const Eigen::MatrixXd& design) {
  const Eigen::Index rows = design.rows(), columns = design.cols();
  WarmStartPlan plan;
  plan.parent.assign(static_cast<std::size_t>(rows), -1);
  plan.wave.assign(static_cast<std::size_t>(rows), 0);
  if (rows == 0) return plan;

  // Each column on the scale of its span, so that a parameter in Pa and one
  // in percent weigh alike.
  Eigen::MatrixXd scaled = design;
  for (Eigen::Index c = 0; c < columns; ++c) {
    const double low = design.col(c).minCoeff(), span = design.col(c).maxCoeff() - low;
    if (span > 0.0)
      scaled.col(c) = (design.col(c).array() - low) / span;
    else
      scaled.col(c).setZero();
  }

  // Waves of doubling size: log2(rows) barriers in all, and each wave at
  // least as wide as everything before it, so the pool stays busy; the
  // later waves, which hold most rows, find a close parent among many.
  Eigen::Index start = kColdStartRows;
  int wave = 1;
  for (Eigen::Index r = std::min(rows, kColdStartRows); r < rows; ++r) {
    if (r >= 2 * start) start *= 2, ++wave;
    Eigen::Index best = 0;
    double best_distance = std::numeric_limits<double>::infinity();
    for (Eigen::Index q = 0; q < start; ++q) {
      const double distance = (scaled.row(r) - scaled.row(q)).squaredNorm();
      if (distance < best_distance) best_distance = distance, best = q;  // strict: ties to the lower row
    }
    plan.parent[static_cast<std::size_t>(r)] = best;
    plan.wave[static_cast<std::size_t>(r)] = wave;
  }
  plan.waves = rows > kColdStartRows ? wave + 1 : 1;
  return plan;
}

}  // namespace ancfit
