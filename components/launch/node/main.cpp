// edgefly-launch: starts the edgefly processes of a launch YAML in dependency order, shows their
// output prefixed by name, and stops them all cleanly. See docs/launch.md.
#include <CLI/CLI.hpp>
#include <iostream>

#include "edgefly/launch/launcher.hpp"
#include "edgefly/launch/supervisor.hpp"

int main(int argc, char** argv) {
  edgefly::launch::LauncherConfig config;
  std::string positional;
  double duration_s = 0.0;
  CLI::App app{"edgefly-launch: run the edgefly processes of a launch file (docs/launch.md)"};
  app.add_option("launch_file", positional, "launch YAML (same as --file)");
  app.add_option("-f,--file", config.file, "launch YAML");
  // allow_extra_args(false): each --var takes one value, so `--var A=1 launch.yaml` keeps the file.
  app.add_option("--var", config.vars, "KEY=VALUE for ${KEY} in the file (repeatable; beats the environment)")
      ->allow_extra_args(false);
  auto* duration = app.add_option("--duration", duration_s, "end the run S seconds after every process is ready")
                       ->check(CLI::PositiveNumber);
  app.add_flag("--dry-run", config.dry_run, "print the resolved commands and env, start nothing");
  app.add_option("--bin-dir", config.bin_dirs, "directory prepended to PATH (repeatable)")->allow_extra_args(false);
  app.add_option("--color", config.colour, "colour the console: auto, always or never")
      ->check(CLI::IsMember({"auto", "always", "never"}));
  try {
    app.parse(argc, argv);
    if (!positional.empty() && !config.file.empty() && positional != config.file) {
      throw CLI::ValidationError("launch_file", "give the launch file once: positional or --file, not both");
    }
    if (config.file.empty()) config.file = positional;
    if (config.file.empty()) throw CLI::RequiredError("a launch file (positional or --file)");
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : edgefly::launch::kExitUsage;
  }
  if (*duration) config.duration_s = duration_s;
  try {
    return edgefly::launch::run_launcher(config);
  } catch (const std::exception& e) {
    std::cerr << "edgefly-launch: " << e.what() << "\n";
    return edgefly::launch::kExitInternal;
  }
}
