// Reading and writing the recorder's odometry.csv / attitude_command.csv (see recording.hpp).
#include <edgefly/identify/mpc_config.hpp>
#include <edgefly/identify/recording.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace edgefly::identify {

const std::vector<std::string> kOdometryColumns{"t_s",    "x_m",    "y_m",      "z_m",       "vx_mps", "vy_mps",
                                                "vz_mps", "roll_rad", "pitch_rad", "yaw_rad"};
const std::vector<std::string> kCommandColumns{"t_s", "roll_rad", "pitch_rad", "yaw_rate_rad_s", "thrust_n"};

namespace {

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream ss(line);
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::string trim(std::string s) {
  const auto not_space = [](unsigned char c) { return !std::isspace(c); };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

/// Parses a CSV with a header into rows of the `wanted` columns (in that order). "nan"/"inf" parse
/// (the aligner drops them); anything else that is not a number is an error naming row and column.
std::vector<std::vector<double>> parse_table(const std::string& text, const std::string& name,
                                             const std::vector<std::string>& wanted) {
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  // Header: the first non-empty line.
  while (std::getline(in, line)) {
    ++line_no;
    if (!trim(line).empty()) break;
  }
  if (trim(line).empty()) throw InputError(name + ": empty file (expected a header line: t_s,...)");
  std::vector<std::string> header = split_csv_line(trim(line));
  for (auto& h : header) h = trim(h);
  std::vector<std::size_t> index;
  for (const auto& w : wanted) {
    const auto it = std::find(header.begin(), header.end(), w);
    if (it == header.end()) {
      std::string have;
      for (const auto& h : header) have += (have.empty() ? "" : ",") + h;
      throw InputError(name + ": line " + std::to_string(line_no) + ": missing column '" + w + "' (header is '" +
                       have + "'; is this the recorder's file?)");
    }
    index.push_back(static_cast<std::size_t>(it - header.begin()));
  }
  std::vector<std::vector<double>> rows;
  int row_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    ++row_no;
    const auto cells = split_csv_line(trim(line));
    if (cells.size() < header.size())
      throw InputError(name + ": row " + std::to_string(row_no) + " (line " + std::to_string(line_no) + "): " +
                       std::to_string(cells.size()) + " cells, the header has " + std::to_string(header.size()) +
                       " (truncated file? remove the row)");
    std::vector<double> row(wanted.size());
    for (std::size_t c = 0; c < wanted.size(); ++c) {
      const std::string cell = trim(cells[index[c]]);
      char* end = nullptr;
      errno = 0;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size())
        throw InputError(name + ": row " + std::to_string(row_no) + " (line " + std::to_string(line_no) +
                         "), column '" + wanted[c] + "': '" + cell + "' is not a number");
      row[c] = v;
    }
    rows.push_back(std::move(row));
  }
  if (rows.empty()) throw InputError(name + ": no data rows after the header (was the recording empty?)");
  return rows;
}

template <typename Row>
int sort_by_time(std::vector<Row>& rows) {
  int reordered = 0;
  for (std::size_t i = 1; i < rows.size(); ++i) reordered += rows[i].t_s < rows[i - 1].t_s;
  if (reordered) std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.t_s < b.t_s; });
  return reordered;
}

}  // namespace

std::vector<OdometryRow> parse_odometry_csv(const std::string& text, const std::string& name) {
  std::vector<OdometryRow> out;
  for (const auto& r : parse_table(text, name, kOdometryColumns)) {
    OdometryRow o;
    o.t_s = r[0];
    for (int i = 0; i < 3; ++i) {
      o.p_W[i] = r[static_cast<std::size_t>(1 + i)];
      o.v_W[i] = r[static_cast<std::size_t>(4 + i)];
    }
    o.roll_rad = r[7];
    o.pitch_rad = r[8];
    o.yaw_rad = r[9];
    out.push_back(o);
  }
  return out;
}

std::vector<CommandRow> parse_command_csv(const std::string& text, const std::string& name, double mass_kg) {
  if (!(mass_kg > 0.0)) throw InputError("mass_kg: " + std::to_string(mass_kg) + " must be > 0");
  std::vector<CommandRow> out;
  for (const auto& r : parse_table(text, name, kCommandColumns)) {
    CommandRow c;
    c.t_s = r[0];
    c.roll_rad = r[1];
    c.pitch_rad = r[2];
    c.yaw_rate_rad_s = r[3];
    c.thrust_mps2 = r[4] / mass_kg;
    out.push_back(c);
  }
  return out;
}

Recording load_run(const std::string& run_dir, double mass_kg) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(run_dir))
    throw InputError(run_dir + ": not a directory (pass the recorder's run folder, e.g. runs/<run>)");
  Recording rec;
  rec.source = run_dir;
  const std::string odom = (fs::path(run_dir) / "odometry.csv").string();
  const std::string cmd = (fs::path(run_dir) / "attitude_command.csv").string();
  rec.odometry = parse_odometry_csv(read_text_file(odom), odom);
  rec.commands = parse_command_csv(read_text_file(cmd), cmd, mass_kg);
  rec.odometry_reordered = sort_by_time(rec.odometry);
  rec.commands_reordered = sort_by_time(rec.commands);
  return rec;
}

void write_run(const std::string& run_dir, const Recording& rec, double mass_kg) {
  namespace fs = std::filesystem;
  fs::create_directories(run_dir);
  std::ostringstream o, c;
  o.precision(12);
  c.precision(12);
  o << "t_s,stamp_ns,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,roll_rad,pitch_rad,yaw_rad\n";
  for (const auto& r : rec.odometry)
    o << r.t_s << ',' << static_cast<long long>(std::llround(r.t_s * 1e9)) << ',' << r.p_W[0] << ',' << r.p_W[1]
      << ',' << r.p_W[2] << ',' << r.v_W[0] << ',' << r.v_W[1] << ',' << r.v_W[2] << ',' << r.roll_rad << ','
      << r.pitch_rad << ',' << r.yaw_rad << '\n';
  c << "t_s,roll_rad,pitch_rad,yaw_rate_rad_s,thrust_n\n";
  for (const auto& r : rec.commands)
    c << r.t_s << ',' << r.roll_rad << ',' << r.pitch_rad << ',' << r.yaw_rate_rad_s << ','
      << r.thrust_mps2 * mass_kg << '\n';
  write_text_file((fs::path(run_dir) / "odometry.csv").string(), o.str());
  write_text_file((fs::path(run_dir) / "attitude_command.csv").string(), c.str());
}

}  // namespace edgefly::identify
