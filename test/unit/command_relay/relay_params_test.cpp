// The relay's schema: defaults valid, every key declared, bad values named with the fix.
#include "edgefly/common/params.hpp"
#include "relay_test_support.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace edgefly::relay {
namespace {

std::string all(const std::vector<std::string>& e) { return params::join(e); }

TEST(CommandRelayParams, DefaultsAreValidAndBound) {
  Params p;
  EXPECT_TRUE(validate(p).empty()) << all(validate(p));
  params::Table table;
  bind(table, p);
  EXPECT_TRUE(table.validate().empty()) << all(table.validate());
  const auto keys = table.keys();
  for (const char* k : {"failsafe.fresh_timeout_s", "failsafe.coast_max_s", "failsafe.fallback_timeout_s",
                        "failsafe.recover_count", "failsafe.land_recovery", "vehicle.mass_kg", "land.rate_mps",
                        "timing.offset_window", "validation.max_age_s"})
    EXPECT_NE(std::find(keys.begin(), keys.end(), k), keys.end()) << k;
  EXPECT_TRUE(table.load_yaml_string("failsafe: {recover_count: 5}\nvehicle: {mass_kg: 1.2}\n").empty());
  EXPECT_EQ(p.failsafe.recover_count, 5);
  EXPECT_DOUBLE_EQ(p.vehicle.mass_kg, 1.2);
}

TEST(CommandRelayParams, BadValuesAreRefusedWithTheKey) {
  Params p;
  p.vehicle.thrust_max_mps2 = 8.0;
  p.failsafe.fresh_timeout_s = 0.5;
  p.land.rate_mps = std::numeric_limits<double>::quiet_NaN();
  std::string e = all(validate(p));
  EXPECT_NE(e.find("land.rate_mps=nan: must be finite and > 0"), std::string::npos) << e;
  p.land.rate_mps = 0.5;
  e = all(validate(p));
  EXPECT_NE(e.find("must contain hover"), std::string::npos) << e;
  EXPECT_NE(e.find("failsafe.fresh_timeout_s=0.5: above validation.max_age_s=0.2"), std::string::npos) << e;
  EXPECT_THROW(Relay(p, 1), std::invalid_argument);
}

}  // namespace
}  // namespace edgefly::relay
