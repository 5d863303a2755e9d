// Backend factory: params.solver selects the optimiser.
#include <edgefly/mpc/ceres_solver.hpp>
#include <edgefly/mpc/riccati_solver.hpp>
#include <edgefly/mpc/solver.hpp>

#include <stdexcept>

namespace edgefly::mpc {

std::unique_ptr<Solver> make_solver(const Params& params) {
  if (params.solver == "riccati") return std::make_unique<RiccatiSolver>(params);
  if (params.solver == "ceres") return std::make_unique<CeresSolver>(params);
  throw std::invalid_argument("solver: '" + params.solver + "' is not one of riccati, ceres");
}

}  // namespace edgefly::mpc
