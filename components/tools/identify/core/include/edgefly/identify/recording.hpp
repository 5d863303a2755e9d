// A recorded flight as edgefly-identify reads it: the recorder's odometry.csv and
// attitude_command.csv of one run folder, loaded into plain arrays (SI units, world frame ENU,
// ZYX Euler angles) and sorted by time. Parse errors name the file, the row and the column.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace edgefly::identify {

/// Raised on unreadable or malformed input (the message names file, row/line and column).
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

/// One row of odometry.csv.
struct OdometryRow {
  double t_s = 0.0;                    // [s] robot time relative to the recorder's origin
  double p_W[3] = {0.0, 0.0, 0.0};     // [m] position, world
  double v_W[3] = {0.0, 0.0, 0.0};     // [m/s] velocity, world
  double roll_rad = 0.0, pitch_rad = 0.0, yaw_rad = 0.0;  // ZYX Euler angles of body in world
};

/// One row of attitude_command.csv, thrust already divided by the mass.
struct CommandRow {
  double t_s = 0.0;             // [s] same origin as OdometryRow::t_s
  double roll_rad = 0.0;        // phi_ref (yaw frame)
  double pitch_rad = 0.0;       // theta_ref
  double yaw_rate_rad_s = 0.0;  // not in the model; kept for completeness
  double thrust_mps2 = 0.0;     // [m/s^2] thrust_n / mass_kg
};

struct Recording {
  std::vector<OdometryRow> odometry;  // sorted by t_s
  std::vector<CommandRow> commands;   // sorted by t_s
  int odometry_reordered = 0;         // rows that were out of time order in the file
  int commands_reordered = 0;
  std::string source;                 // where it came from (for messages)
};

/// Column names the recorder writes (the order in the file does not matter; extra columns are ignored).
extern const std::vector<std::string> kOdometryColumns;  // t_s x_m ... yaw_rad
extern const std::vector<std::string> kCommandColumns;   // t_s roll_rad pitch_rad yaw_rate_rad_s thrust_n

/// Parses odometry.csv text. `name` is used in error messages. Throws InputError.
std::vector<OdometryRow> parse_odometry_csv(const std::string& text, const std::string& name);
/// Parses attitude_command.csv text; thrust_mps2 = thrust_n / mass_kg. Throws InputError.
std::vector<CommandRow> parse_command_csv(const std::string& text, const std::string& name, double mass_kg);

/// Loads <run_dir>/odometry.csv and <run_dir>/attitude_command.csv and sorts both by time.
Recording load_run(const std::string& run_dir, double mass_kg);

/// Writes a recording in the recorder's CSV format (used by tests and to export synthetic flights).
/// thrust_n = thrust_mps2 * mass_kg; stamp_ns is t_s in ns.
void write_run(const std::string& run_dir, const Recording& recording, double mass_kg);

}  // namespace edgefly::identify
