// Wind acting on the simulated vehicle: a constant mean plus a seeded gust process (one
// Ornstein-Uhlenbeck / first-order Gauss-Markov process per world axis, the usual turbulence
// stand-in), so runs are reproducible and the MPC sees a realistic slowly varying disturbance.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <vector>

namespace edgefly::vehicle {

struct WindParams {
  std::vector<double> mean_W = {0.0, 0.0, 0.0};  // [m/s] constant wind, world ENU
  double gust_std_mps = 0.0;                     // [m/s] stationary std of the gust per axis; 0 = no gusts
  double gust_time_constant_s = 2.0;             // [s] correlation time of the gusts
  int seed = 1;                                  // gust random seed (same seed, same wind)
};

class WindModel {
 public:
  explicit WindModel(const WindParams& params);
  /// Advances the gust process by dt_s and returns the wind [m/s], world.
  const Eigen::Vector3d& step(double dt_s);
  const Eigen::Vector3d& wind_W() const { return wind_W_; }

 private:
  Eigen::Vector3d mean_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d gust_W_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d wind_W_ = Eigen::Vector3d::Zero();
  double gust_std_mps_ = 0.0;
  double gust_time_constant_s_ = 1.0;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace edgefly::vehicle
