// Seeded wind: constant mean + Ornstein-Uhlenbeck gusts, discretised exactly so the gust
// statistics do not depend on the sim rate.
#include "edgefly/state_publisher/wind.hpp"

#include <cmath>

namespace edgefly::vehicle {

WindModel::WindModel(const WindParams& params)
    : gust_std_mps_(params.gust_std_mps),
      gust_time_constant_s_(params.gust_time_constant_s > 0.0 ? params.gust_time_constant_s : 1.0),
      rng_(static_cast<std::uint64_t>(params.seed)) {
  for (std::size_t i = 0; i < 3 && i < params.mean_W.size(); ++i) mean_W_(static_cast<int>(i)) = params.mean_W[i];
  if (gust_std_mps_ > 0.0) {
    // Start from the stationary distribution rather than from calm, so there is no warm-up.
    for (int i = 0; i < 3; ++i) gust_W_(i) = gust_std_mps_ * normal_(rng_);
  }
  wind_W_ = mean_W_ + gust_W_;
}

const Eigen::Vector3d& WindModel::step(double dt_s) {
  if (gust_std_mps_ > 0.0 && dt_s > 0.0) {
    const double a = std::exp(-dt_s / gust_time_constant_s_);
    const double b = gust_std_mps_ * std::sqrt(1.0 - a * a);
    for (int i = 0; i < 3; ++i) gust_W_(i) = a * gust_W_(i) + b * normal_(rng_);
  }
  wind_W_ = mean_W_ + gust_W_;
  return wind_W_;
}

}  // namespace edgefly::vehicle
