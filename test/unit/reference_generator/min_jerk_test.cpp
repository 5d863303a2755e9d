// Quintic boundary conditions, the jerk-cost matrix, and the spline's C2 joints and optimality.
#include "edgefly/reference_generator/min_jerk.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace edgefly::reference {
namespace {

double jerk_integral(const Quintic& q) {
  // Simpson's rule on the squared jerk (a quartic: error ~h^4, 1e-8 relative at 200 intervals).
  const int n = 200;
  const double h = q.duration_s() / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    sum += w * std::pow(q.jerk(i * h), 2);
  }
  return sum * h / 3.0;
}

TEST(ReferenceGeneratorMinJerk, QuinticMeetsBothBoundaryStates) {
  const AxisState s0{1.0, -0.5, 0.3}, s1{4.0, 2.0, -1.0};
  const Quintic q(s0, s1, 2.5);
  const AxisState a = q.at(0.0), b = q.at(2.5);
  EXPECT_NEAR(a.p, s0.p, 1e-12);
  EXPECT_NEAR(a.v, s0.v, 1e-12);
  EXPECT_NEAR(a.a, s0.a, 1e-12);
  EXPECT_NEAR(b.p, s1.p, 1e-10);
  EXPECT_NEAR(b.v, s1.v, 1e-10);
  EXPECT_NEAR(b.a, s1.a, 1e-10);
}

TEST(ReferenceGeneratorMinJerk, RestToRestIsTheClassicalProfile) {
  // x = d (10 s^3 - 15 s^4 + 6 s^5): peak speed 1.875 d/T at the middle, peak accel 5.7735 d/T^2.
  const double d = 3.0, T = 2.0;
  const Quintic q({0, 0, 0}, {d, 0, 0}, T);
  EXPECT_NEAR(q.at(T / 2).p, d / 2, 1e-12);
  EXPECT_NEAR(q.at(T / 2).v, 1.875 * d / T, 1e-12);
  const double s = 0.5 - std::sqrt(3.0) / 6.0;  // where the acceleration peaks
  EXPECT_NEAR(q.at(s * T).a, 5.773502691896258 * d / (T * T), 1e-9);
}

TEST(ReferenceGeneratorMinJerk, JerkCostMatrixMatchesTheIntegral) {
  const AxisState s0{0.2, 1.0, -2.0}, s1{-1.0, 0.5, 3.0};
  const double T = 1.7;
  Eigen::Matrix<double, 6, 1> b;
  b << s0.p, s0.v, s0.a, s1.p, s1.v, s1.a;
  const double from_matrix = b.dot(Quintic::jerk_cost(T) * b);
  EXPECT_NEAR(from_matrix, jerk_integral(Quintic(s0, s1, T)), 1e-6 * from_matrix);
}

TEST(ReferenceGeneratorMinJerk, SplineInterpolatesStartsAndEndsAtRest) {
  const std::vector<double> t{0.0, 1.5, 2.5, 4.5, 5.0};
  Eigen::MatrixXd x(5, 2);
  x << 0, 1, 2, -1, 2.5, 0, 1, 3, 1.2, 3;
  const MinJerkSpline s(t, x);
  for (int i = 0; i < 5; ++i)
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(s.at(t[static_cast<std::size_t>(i)], k).p, x(i, k), 1e-9) << i << "," << k;
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(s.at(0.0, k).v, 0.0, 1e-12);
    EXPECT_NEAR(s.at(0.0, k).a, 0.0, 1e-12);
    EXPECT_NEAR(s.at(5.0, k).v, 0.0, 1e-9);
    EXPECT_NEAR(s.at(5.0, k).a, 0.0, 1e-9);
    EXPECT_NEAR(s.at(7.0, k).p, x(4, k), 1e-9);  // holds the end at rest
  }
}

TEST(ReferenceGeneratorMinJerk, SplineIsC2AtEveryJointNumerically) {
  const std::vector<double> t{0.0, 1.0, 1.4, 3.0, 3.5, 6.0};
  Eigen::MatrixXd x(6, 1);
  x << 0, 2, 2.3, -1, 0.5, 4;
  const MinJerkSpline s(t, x);
  const double eps = 1e-7;
  int nonzero_a = 0;
  for (std::size_t i = 1; i + 1 < t.size(); ++i) {
    const AxisState l = s.at(t[i] - eps, 0), r = s.at(t[i] + eps, 0);
    EXPECT_NEAR(l.p, r.p, 1e-6) << "joint " << i;
    EXPECT_NEAR(l.v, r.v, 1e-5) << "joint " << i;
    EXPECT_NEAR(l.a, r.a, 1e-4) << "joint " << i;
    if (std::fabs(s.at(t[i], 0).a) > 0.1) ++nonzero_a;
  }
  EXPECT_GE(nonzero_a, 2) << "joints are not stop-and-go: accelerations are carried through";
}

TEST(ReferenceGeneratorMinJerk, InteriorStatesMinimiseTheJerkIntegral) {
  const std::vector<double> t{0.0, 1.0, 2.2, 3.0};
  Eigen::MatrixXd x(4, 1);
  x << 0, 1.5, 0.5, 2;
  const MinJerkSpline s(t, x);
  auto cost = [&](double dv1, double da2) {
    double J = 0.0;
    for (std::size_t i = 0; i + 1 < t.size(); ++i) {
      AxisState a = s.at(t[i], 0), b = s.at(t[i + 1], 0);
      if (i == 1) a.v += dv1;
      if (i == 0) b.v += dv1;
      if (i == 2) a.a += da2;
      if (i == 1) b.a += da2;
      if (i == 0) a = {x(0, 0), 0, 0};
      if (i + 2 == t.size()) b = {x(3, 0), 0, 0};
      J += jerk_integral(Quintic(a, b, t[i + 1] - t[i]));
    }
    return J;
  };
  const double J0 = cost(0, 0);
  EXPECT_GT(cost(0.05, 0), J0);
  EXPECT_GT(cost(-0.05, 0), J0);
  EXPECT_GT(cost(0, 0.05), J0);
  EXPECT_GT(cost(0, -0.05), J0);
}

TEST(ReferenceGeneratorMinJerk, RefusesNonIncreasingKnots) {
  Eigen::MatrixXd x(3, 1);
  x << 0, 1, 2;
  EXPECT_THROW(MinJerkSpline({0.0, 1.0, 1.0}, x), std::invalid_argument);
  EXPECT_THROW(MinJerkSpline({0.0}, Eigen::MatrixXd::Zero(1, 1)), std::invalid_argument);
}

}  // namespace
}  // namespace edgefly::reference
