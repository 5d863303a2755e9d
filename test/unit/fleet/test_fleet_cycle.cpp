// The fleet executables' per-vehicle cycles closed in process, without DDS: three vehicles of
// edgefly-fleet-sim (VehicleSim: physics, relay::RelayCycle, reference) each flown by one
// mpc::MpcCycle of edgefly-mpc-fleet, message by message as DDS would carry them. They fly, and
// once warm a whole fleet period allocates nothing, through operator new or Eigen's heap
// (alloc_check.hpp: this binary recompiles the libraries under test to see the latter).
#include "alloc_check.hpp"
#include "vehicle_sim.hpp"

#include <edgefly/common/clock.hpp>
#include <edgefly/fleet/layout.hpp>
#include <edgefly/mpc/mpc_cycle.hpp>
#include <edgefly/reference_generator/trajectory.hpp>
#include <edgefly/state_publisher/vehicle_config.hpp>

#include <gtest/gtest.h>

#include <memory>

namespace edgefly::fleet {
namespace {

constexpr TimeNs kMs = 1'000'000;
TimeNs g_now_ns = 0;  // the fleet's clock in this test
TimeNs test_clock() { return g_now_ns; }

struct Fleet {
  metrics::Registry registry;
  std::vector<std::unique_ptr<VehicleSim>> sims;
  std::vector<std::unique_ptr<mpc::MpcCycle>> mpcs;

  explicit Fleet(int n) {
    LayoutParams layout_params;
    layout_params.vehicles = n;
    const vehicle::VehicleParams vp = vehicle::load_vehicle_params(EDGEFLY_URDF, {});
    reference::Params traj;  // the paper's circle at 2 m
    const ReferenceSample curve0 = [&] {
      reference::Params base = traj;
      base.ramp.duration_s = 0.0;
      return reference::Trajectory::from_params(base).sample(0.0);
    }();
    VehicleSimSettings settings;
    settings.relay.validation.early_tolerance_s = 0.02;  // as components/fleet/config/fleet_sim.yaml
    settings.relay.vehicle.mass_kg = vp.mass_kg;
    settings.preview_count = reference::preview_count(traj);
    settings.capacity = 4000;
    settings.clock_ns = &test_clock;
    for (const VehicleSlot& w : layout(layout_params)) {
      reference::Params tp = traj;
      tp.altitude_m += w.altitude_offset_m;
      tp.start.p_m = {curve0.p_W.x(), curve0.p_W.y(), 0.0};
      vehicle::SimParams sp;
      const Eigen::Vector3d spawn = rotate_point({curve0.p_W.x(), curve0.p_W.y(), 0.0}, {0.0, 0.0}, w.phase_rad);
      sp.initial_p_W = {spawn.x(), spawn.y(), 0.0};
      sims.push_back(std::make_unique<VehicleSim>(w, tp, vp, sp, settings));
      mpcs.push_back(std::make_unique<mpc::MpcCycle>(mpc::Params{}, mpc::GateParams{},
                                                     mpc::CycleOptions{"mpc-a", 7, 1}, registry,
                                                     "vehicle=\"" + w.ns + "\""));
    }
  }

  /// One fleet period at g_now_ns, every message taking the path DDS would give it.
  void period(std::uint64_t cycle) {
    const bool with_reference = cycle % 5 == 0;  // 20 Hz, as the fleet's config
    const bool with_status = cycle % 10 == 0;
    for (std::size_t i = 0; i < sims.size(); ++i) {
      VehicleSim& v = *sims[i];
      mpc::MpcCycle& m = *mpcs[i];
      v.tick(g_now_ns, with_reference, with_status);
      if (with_reference) m.commit_reference(m.convert_reference(v.reference_msg()));
      if (with_status) {
        EXPECT_TRUE(m.on_relay_status(v.status_msg()));  // what the vehicle flew
      }
      if (m.on_odometry(v.odometry_msg(), g_now_ns + 300'000) || !m.take()) continue;
      m.solve();
      const relay::CommandResult& r = v.on_command(m.command_msg(), g_now_ns + 600'000);
      if (r.timed) m.on_loop_timing(v.timing_msg());
    }
  }
};

TEST(FleetCycle, ThreeVehiclesFlyWithoutAllocatingPerCycle) {
  Fleet fleet(3);
  g_now_ns = now_wall_ns();
  long operator_new = 0, eigen = 0;
  const int cycles = 900, warmup = 600;  // 9 s flown: take-off, ramp-in, 3 s counted
  for (int c = 0; c < cycles; ++c) {
    edgefly::test::AllocationScope scope;
    fleet.period(static_cast<std::uint64_t>(c));
    if (c >= warmup) {
      operator_new += scope.counted().operator_new;
      eigen += scope.counted().eigen;
    }
    g_now_ns += 10 * kMs;
  }
  for (std::size_t i = 0; i < fleet.sims.size(); ++i) {
    const VehicleSim& v = *fleet.sims[i];
    SCOPED_TRACE(v.where().ns);
    EXPECT_EQ(v.relay().state(), relay::RelayState::kNominal);
    EXPECT_GT(v.relay().counters().accepted, static_cast<std::uint64_t>(cycles - 100));
    EXPECT_GT(v.vehicle().state().p_W.z(), 1.0);  // it took off
    EXPECT_EQ(fleet.mpcs[i]->gate().rejected().total(), 0u);
    EXPECT_EQ(fleet.mpcs[i]->gate().skipped_rate(), 0u);
    EXPECT_GT(fleet.mpcs[i]->controller().steps_with_feedback(), 500u);  // the relay's feedback was used
  }
  EXPECT_EQ(operator_new, 0);
  EXPECT_EQ(eigen, 0);
}

}  // namespace
}  // namespace edgefly::fleet
