// Quintic boundary-value segments and the global minimum-jerk spline (a sparse quadratic program
// in the interior velocities and accelerations, solved once per axis with one factorisation).
#include "edgefly/reference_generator/min_jerk.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace edgefly::reference {

Eigen::Matrix<double, 6, 6> Quintic::coefficient_map(double T) {
  // Closed form of the quintic meeting (p0, v0, a0) at 0 and (p1, v1, a1) at T.
  const double T2 = T * T, T3 = T2 * T, T4 = T3 * T, T5 = T4 * T;
  Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
  //            p0            v0              a0              p1            v1            a1
  A.row(0) << 1.0, 0.0, 0.0, 0.0, 0.0, 0.0;
  A.row(1) << 0.0, 1.0, 0.0, 0.0, 0.0, 0.0;
  A.row(2) << 0.0, 0.0, 0.5, 0.0, 0.0, 0.0;
  A.row(3) << -20.0 / (2 * T3), -12.0 / (2 * T2), -3.0 / (2 * T), 20.0 / (2 * T3), -8.0 / (2 * T2), 1.0 / (2 * T);
  A.row(4) << 30.0 / (2 * T4), 16.0 / (2 * T3), 3.0 / (2 * T2), -30.0 / (2 * T4), 14.0 / (2 * T3), -2.0 / (2 * T2);
  A.row(5) << -12.0 / (2 * T5), -6.0 / (2 * T4), -1.0 / (2 * T3), 12.0 / (2 * T5), -6.0 / (2 * T4), 1.0 / (2 * T3);
  return A;
}

Eigen::Matrix<double, 6, 6> Quintic::jerk_cost(double T) {
  // For monomials t^i, t^j (i, j >= 3): integral of their third derivatives' product over [0, T].
  Eigen::Matrix<double, 6, 6> Q = Eigen::Matrix<double, 6, 6>::Zero();
  for (int i = 3; i < 6; ++i) {
    for (int j = 3; j < 6; ++j) {
      const double di = i * (i - 1) * (i - 2), dj = j * (j - 1) * (j - 2);
      const int power = i + j - 5;
      Q(i, j) = di * dj * std::pow(T, power) / power;
    }
  }
  const Eigen::Matrix<double, 6, 6> A = coefficient_map(T);
  return A.transpose() * Q * A;
}

Quintic::Quintic(const AxisState& s0, const AxisState& s1, double duration_s) : duration_s_(duration_s) {
  if (!(duration_s > 0.0)) throw std::invalid_argument("quintic duration must be > 0, got " + std::to_string(duration_s));
  Eigen::Matrix<double, 6, 1> b;
  b << s0.p, s0.v, s0.a, s1.p, s1.v, s1.a;
  const Eigen::Matrix<double, 6, 1> c = coefficient_map(duration_s) * b;
  for (int i = 0; i < 6; ++i) c_[static_cast<std::size_t>(i)] = c(i);
}

AxisState Quintic::at(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  const auto& c = c_;
  AxisState s;
  s.p = c[0] + t * (c[1] + t * (c[2] + t * (c[3] + t * (c[4] + t * c[5]))));
  s.v = c[1] + t * (2 * c[2] + t * (3 * c[3] + t * (4 * c[4] + t * 5 * c[5])));
  s.a = 2 * c[2] + t * (6 * c[3] + t * (12 * c[4] + t * 20 * c[5]));
  return s;
}

double Quintic::jerk(double t_s) const {
  const double t = std::clamp(t_s, 0.0, duration_s_);
  return 6 * c_[3] + t * (24 * c_[4] + t * 60 * c_[5]);
}

MinJerkSpline::MinJerkSpline(const std::vector<double>& knots_s, const Eigen::MatrixXd& values) : knots_s_(knots_s) {
  const int n = static_cast<int>(knots_s.size());
  if (n < 2) throw std::invalid_argument("a spline needs at least 2 knots, got " + std::to_string(n));
  if (values.rows() != n) throw std::invalid_argument("spline values: one row per knot expected");
  for (int i = 1; i < n; ++i) {
    if (!(knots_s[static_cast<std::size_t>(i)] > knots_s[static_cast<std::size_t>(i - 1)]))
      throw std::invalid_argument("spline knot " + std::to_string(i) + ": times must be strictly increasing");
  }
  // Unknowns: (v_i, a_i) of interior knots i = 1..n-2; the ends are at rest. Cost sum_s b_s^T M_s b_s
  // with b_s = S_s x + f_s gives the normal equations H x = -g, H = sum S^T M S, g = sum S^T M f.
  const int unknowns = 2 * (n - 2);
  const int axes = static_cast<int>(values.cols());
  Eigen::MatrixXd x = Eigen::MatrixXd::Zero(std::max(unknowns, 0), axes);
  if (unknowns > 0) {
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::MatrixXd g = Eigen::MatrixXd::Zero(unknowns, axes);
    for (int s = 0; s + 1 < n; ++s) {
      const double T = knots_s[static_cast<std::size_t>(s + 1)] - knots_s[static_cast<std::size_t>(s)];
      const Eigen::Matrix<double, 6, 6> M = Quintic::jerk_cost(T);
      // Global unknown index of each boundary entry (-1: fixed).
      std::array<int, 6> idx{-1, s > 0 ? 2 * (s - 1) : -1, s > 0 ? 2 * (s - 1) + 1 : -1,
                             -1, s + 1 < n - 1 ? 2 * s : -1, s + 1 < n - 1 ? 2 * s + 1 : -1};
      for (int li = 0; li < 6; ++li) {
        if (idx[static_cast<std::size_t>(li)] < 0) continue;
        const int gi = idx[static_cast<std::size_t>(li)];
        for (int lj = 0; lj < 6; ++lj) {
          const int gj = idx[static_cast<std::size_t>(lj)];
          if (gj >= 0) {
            triplets.emplace_back(gi, gj, M(li, lj));
          } else if (lj == 0 || lj == 3) {  // fixed positions; fixed end v, a are zero
            g.row(gi) += M(li, lj) * values.row(lj == 0 ? s : s + 1);
          }
        }
      }
    }
    Eigen::SparseMatrix<double> H(unknowns, unknowns);
    H.setFromTriplets(triplets.begin(), triplets.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(H);
    if (ldlt.info() != Eigen::Success) throw std::invalid_argument("minimum-jerk spline: singular system (check the knot times)");
    x = ldlt.solve(-g);
  }
  segments_.assign(static_cast<std::size_t>(axes), {});
  for (int k = 0; k < axes; ++k) {
    auto state = [&](int i) {
      AxisState st;
      st.p = values(i, k);
      if (i > 0 && i < n - 1) {
        st.v = x(2 * (i - 1), k);
        st.a = x(2 * (i - 1) + 1, k);
      }
      return st;
    };
    auto& segs = segments_[static_cast<std::size_t>(k)];
    segs.reserve(static_cast<std::size_t>(n - 1));
    for (int s = 0; s + 1 < n; ++s) {
      segs.emplace_back(state(s), state(s + 1),
                        knots_s[static_cast<std::size_t>(s + 1)] - knots_s[static_cast<std::size_t>(s)]);
    }
  }
}

AxisState MinJerkSpline::at(double t_s, int axis) const {
  const auto& segs = segments_.at(static_cast<std::size_t>(axis));
  if (t_s <= knots_s_.front()) return segs.front().at(0.0);
  if (t_s >= knots_s_.back()) return segs.back().at(segs.back().duration_s());
  // Segment s covers [knot_s, knot_{s+1}).
  const auto it = std::upper_bound(knots_s_.begin(), knots_s_.end(), t_s);
  const auto s = static_cast<std::size_t>(std::distance(knots_s_.begin(), it) - 1);
  return segs[s].at(t_s - knots_s_[s]);
}

}  // namespace edgefly::reference
