// Model (Eq. 1, forward Euler) and Ceres residuals: analytic Jacobians against automatic differentiation.
#include <edgefly/mpc/ceres_dynamics_defect.hpp>
#include <edgefly/mpc/ceres_input_terms.hpp>
#include <edgefly/mpc/ceres_state_cost.hpp>
#include <edgefly/mpc/model.hpp>

#include <ceres/autodiff_cost_function.h>
#include <gtest/gtest.h>

#include <random>
#include <vector>

namespace edgefly::mpc {
namespace {

constexpr double kTol = 1e-9;

// Autodiff twins of each residual: the same math, templated.
struct EulerStepFunctor {
  const Model* model;
  double dt;
  template <typename T>
  bool operator()(const T* x, const T* u, T* out) const {
    model->step(x, u, dt, out);
    return true;
  }
};
struct DefectFunctor {
  const Model* model;
  double dt, mu;
  StateVec lambda;
  template <typename T>
  bool operator()(const T* x, const T* u, const T* x_next, T* r) const {
    T f[kNx];
    model->step(x, u, dt, f);
    for (int i = 0; i < kNx; ++i) r[i] = std::sqrt(mu) * (f[i] - x_next[i] + lambda[i] / mu);
    return true;
  }
};
struct StateCostFunctor {
  StateVec ref, sq;
  template <typename T>
  bool operator()(const T* x, T* r) const {
    for (int i = 0; i < kNx; ++i) r[i] = sq[i] * (x[i] - ref[i]);
    return true;
  }
};
struct InputTermsFunctor {
  InputVec ref, sq_u, sq_du;
  template <typename T>
  bool operator()(const T* u, const T* u_prev, T* r) const {
    for (int i = 0; i < kNu; ++i) r[i] = sq_u[i] * (u[i] - ref[i]);
    for (int i = 0; i < kNu; ++i) r[kNu + i] = sq_du[i] * (u[i] - u_prev[i]);
    return true;
  }
};

/// Evaluates both cost functions at the same parameters; compares residuals and every Jacobian.
void expect_same(const ceres::CostFunction& analytic, const ceres::CostFunction& autodiff,
                 const std::vector<std::vector<double>>& params) {
  const int nr = analytic.num_residuals();
  ASSERT_EQ(nr, autodiff.num_residuals());
  const auto& sizes = analytic.parameter_block_sizes();
  ASSERT_EQ(sizes, autodiff.parameter_block_sizes());
  std::vector<const double*> p;
  for (const auto& b : params) p.push_back(b.data());
  std::vector<double> r1(static_cast<std::size_t>(nr)), r2(static_cast<std::size_t>(nr));
  std::vector<std::vector<double>> j1, j2;
  std::vector<double*> j1p, j2p;
  for (int s : sizes) {
    j1.emplace_back(static_cast<std::size_t>(nr * s));
    j2.emplace_back(static_cast<std::size_t>(nr * s));
  }
  for (std::size_t b = 0; b < sizes.size(); ++b) {
    j1p.push_back(j1[b].data());
    j2p.push_back(j2[b].data());
  }
  ASSERT_TRUE(analytic.Evaluate(p.data(), r1.data(), j1p.data()));
  ASSERT_TRUE(autodiff.Evaluate(p.data(), r2.data(), j2p.data()));
  for (int i = 0; i < nr; ++i) {
    ASSERT_TRUE(std::isfinite(r1[static_cast<std::size_t>(i)]));
    EXPECT_NEAR(r1[static_cast<std::size_t>(i)], r2[static_cast<std::size_t>(i)], kTol) << "residual " << i;
  }
  for (std::size_t b = 0; b < sizes.size(); ++b)
    for (std::size_t i = 0; i < j1[b].size(); ++i) {
      ASSERT_TRUE(std::isfinite(j1[b][i])) << "block " << b << " entry " << i;
      EXPECT_NEAR(j1[b][i], j2[b][i], kTol) << "block " << b << " entry " << i;
    }
  // Residuals alone (no Jacobians requested) must match too.
  ASSERT_TRUE(analytic.Evaluate(p.data(), r1.data(), nullptr));
  for (int i = 0; i < nr; ++i) EXPECT_NEAR(r1[static_cast<std::size_t>(i)], r2[static_cast<std::size_t>(i)], kTol);
}

struct Random {
  std::mt19937 gen{42};
  double uniform(double a, double b) { return std::uniform_real_distribution<double>(a, b)(gen); }
  StateVec state() {
    StateVec x;
    for (int i = 0; i < 6; ++i) x[i] = uniform(-3, 3);
    x[kRoll] = uniform(-0.6, 0.6);
    x[kPitch] = uniform(-0.6, 0.6);
    return x;
  }
  InputVec input() { return {uniform(2, 20), uniform(-0.6, 0.6), uniform(-0.6, 0.6)}; }
  static std::vector<double> v(const Eigen::VectorXd& e) { return {e.data(), e.data() + e.size()}; }
};

Model random_model(Random& rnd) {
  Model m;
  for (double& a : m.drag) a = rnd.uniform(0.0, 0.5);
  m.k_roll = rnd.uniform(0.8, 1.2);
  m.k_pitch = rnd.uniform(0.8, 1.2);
  m.tau_roll_s = rnd.uniform(0.05, 0.3);
  m.tau_pitch_s = rnd.uniform(0.05, 0.3);
  m.thrust_scale = rnd.uniform(0.8, 1.2);
  m.set_yaw(rnd.uniform(-3.1, 3.1));
  return m;
}

// Wraps Model::step_jacobians as a CostFunction so it can be compared like the residuals.
class EulerStepAnalytic final : public ceres::SizedCostFunction<kNx, kNx, kNu> {
 public:
  EulerStepAnalytic(const Model* m, double dt) : m_(m), dt_(dt) {}
  bool Evaluate(double const* const* p, double* r, double** J) const override {
    StateVec f;
    StateMat A;
    InputMat B;
    m_->step_jacobians(Eigen::Map<const StateVec>(p[0]), Eigen::Map<const InputVec>(p[1]), dt_, &f, &A, &B);
    Eigen::Map<StateVec> res(r);
    res = f;
    using JacX = Eigen::Map<Eigen::Matrix<double, kNx, kNx, Eigen::RowMajor>>;
    using JacU = Eigen::Map<Eigen::Matrix<double, kNx, kNu, Eigen::RowMajor>>;
    if (J && J[0]) JacX{J[0]} = A;
    if (J && J[1]) JacU{J[1]} = B;
    return true;
  }

 private:
  const Model* m_;
  double dt_;
};

TEST(MpcModel, EulerJacobiansMatchAutoDiff) {
  Random rnd;
  for (int trial = 0; trial < 200; ++trial) {
    const Model m = random_model(rnd);
    const double dt = rnd.uniform(0.005, 0.05);
    const EulerStepAnalytic analytic(&m, dt);
    const ceres::AutoDiffCostFunction<EulerStepFunctor, kNx, kNx, kNu> autodiff(new EulerStepFunctor{&m, dt});
    expect_same(analytic, autodiff, {Random::v(rnd.state()), Random::v(rnd.input())});
  }
}

TEST(MpcModel, HoverIsAnEquilibrium) {
  Params p;
  const Model m = Model::from(p);
  StateVec x = StateVec::Zero();
  x.segment<3>(kPx) << 1.0, -2.0, 3.0;
  const StateVec next = m.step(x, InputVec(kGravity_mps2, 0.0, 0.0), p.dt_s);
  EXPECT_LT((next - x).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(MpcModel, YawRotatesTheHorizontalThrust) {
  Model m;
  m.set_yaw(1.5707963267948966);  // 90 deg: pitching forward accelerates along +y
  StateVec x = StateVec::Zero();
  x[kPitch] = 0.1;
  StateVec xdot;
  m.derivative(x.data(), InputVec(10.0, 0.0, 0.1).data(), xdot.data());
  EXPECT_NEAR(xdot[kVx], 0.0, 1e-12);
  EXPECT_NEAR(xdot[kVy], 10.0 * std::sin(0.1), 1e-12);
}

TEST(MpcCeresResiduals, DynamicsDefectMatchesAutoDiff) {
  Random rnd;
  for (int trial = 0; trial < 100; ++trial) {
    const Model m = random_model(rnd);
    const double dt = 0.01, mu = rnd.uniform(1.0, 1e4);
    StateVec lambda;
    for (int i = 0; i < kNx; ++i) lambda[i] = rnd.uniform(-10, 10);
    const DynamicsDefect analytic(&m, dt, &mu, &lambda);
    const ceres::AutoDiffCostFunction<DefectFunctor, kNx, kNx, kNu, kNx> autodiff(
        new DefectFunctor{&m, dt, mu, lambda});
    expect_same(analytic, autodiff, {Random::v(rnd.state()), Random::v(rnd.input()), Random::v(rnd.state())});
  }
}

TEST(MpcCeresResiduals, StateAndInputTermsMatchAutoDiff) {
  Random rnd;
  for (int trial = 0; trial < 50; ++trial) {
    const StateVec ref = rnd.state(), sq = rnd.state().cwiseAbs();
    const StateCost sc(&ref, &sq);
    const ceres::AutoDiffCostFunction<StateCostFunctor, kNx, kNx> sc_ad(new StateCostFunctor{ref, sq});
    expect_same(sc, sc_ad, {Random::v(rnd.state())});

    const InputVec uref = rnd.input(), usq = rnd.input().cwiseAbs(), dusq = rnd.input().cwiseAbs();
    const InputTerms it(&uref, &usq, &dusq);
    const ceres::AutoDiffCostFunction<InputTermsFunctor, 2 * kNu, kNu, kNu> it_ad(
        new InputTermsFunctor{uref, usq, dusq});
    expect_same(it, it_ad, {Random::v(rnd.input()), Random::v(rnd.input())});
  }
}

}  // namespace
}  // namespace edgefly::mpc

namespace edgefly::mpc {
namespace {

TEST(MpcModel, StructuredJacobianProductsEqualDenseOnes) {
  Random rnd;
  for (int trial = 0; trial < 20; ++trial) {
    const Model m = random_model(rnd);
    StateMat A;
    m.step_jacobians(rnd.state(), rnd.input(), 0.01, nullptr, &A, nullptr);
    const StateMat P = StateMat::Random();
    const Eigen::Matrix<double, kNu, kNx> R = Eigen::Matrix<double, kNu, kNx>::Random();
    EXPECT_LT((times_A<kNx>(P, A) - P * A).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((times_A<kNu>(R, A) - R * A).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((A_transpose_times<kNx>(A, P) - A.transpose() * P).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(MpcModel, StructuredInputJacobianProductsEqualDenseOnes) {
  Random rnd;
  for (int trial = 0; trial < 20; ++trial) {
    const Model m = random_model(rnd);
    InputMat B;
    m.step_jacobians(rnd.state(), rnd.input(), 0.01, nullptr, nullptr, &B);
    ASSERT_GT(B.cwiseAbs().maxCoeff(), 0.0);
    const StateMat P = StateMat::Random();
    const Eigen::Matrix<double, kNu, kNx> R = Eigen::Matrix<double, kNu, kNx>::Random();
    const Eigen::Matrix<double, kNx, kNu> M = Eigen::Matrix<double, kNx, kNu>::Random();
    const InputVec du = InputVec::Random();
    EXPECT_LT((times_B<kNx>(P, B) - P * B).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((times_B<kNu>(R, B) - R * B).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((B_transpose_times<kNx>(B, P) - B.transpose() * P).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((B_transpose_times<kNu>(B, M) - B.transpose() * M).cwiseAbs().maxCoeff(), 1e-14);
    EXPECT_LT((B_times(B, du) - B * du).cwiseAbs().maxCoeff(), 1e-14);
  }
}

}  // namespace
}  // namespace edgefly::mpc
