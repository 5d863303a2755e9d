// libFuzzer target: the URDF loader (edgefly::vehicle::load_urdf_string). Property: any XML yields
// either validated VehicleParams (finite, positive mass, at least one rotor) or a UrdfError naming
// the problem; never a crash, another exception or a sanitizer report.
#include "edgefly/state_publisher/vehicle_params.hpp"

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  try {
    const auto p = edgefly::vehicle::load_urdf_string(xml, {}, "<fuzz>");
    // The loader validates; what it returns must pass its own validation and be physically usable.
    if (!edgefly::vehicle::validate(p).empty() || !(p.mass_kg > 0.0) || !std::isfinite(p.mass_kg) ||
        p.rotor_count() < 1 || !p.inertia_B_kgm2.allFinite())
      std::abort();
  } catch (const edgefly::vehicle::UrdfError&) {
  }
  return 0;
}
