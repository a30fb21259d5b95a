// plumb: calibrate inertial sensors without a turntable. A thin layer over the library:
// parse flags, call plumb::, print. Exit codes: see errors.hpp and the README.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>

#include "commands.hpp"
#include "common.hpp"
#include "errors.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/atomic_file.hpp"
#include "report_output.hpp"

int main(int argc, char** argv) {
  CLI::App app{"plumb: calibrate accelerometers, gyroscopes and magnetometers without a turntable"};
  app.set_version_flag("--version", std::string("plumb ") + PLUMB_VERSION);
  app.require_subcommand(1);
  plumb::cli::add_calibrate(app);
  plumb::cli::add_apply(app);
  plumb::cli::add_compare(app);
  plumb::cli::add_inspect(app);
  plumb::cli::add_export(app);
  plumb::cli::add_simulate(app);
  plumb::cli::add_record(app);
  plumb::cli::add_noise(app);
  plumb::cli::add_simulate_still(app);
  plumb::cli::add_plan(app);
  plumb::cli::add_track(app);
  plumb::cli::guard_output_flags(app);
  plumb::cli::remember_command_line(argc, argv);
  // An interrupted command leaves none of its temporary files behind.
  plumb::io::remove_temporary_files_on_signals();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "plumb: %s\n", e.what());
    return static_cast<int>(plumb::cli::ExitCode::kUsage);
  } catch (const plumb::Error& e) {
    std::fprintf(stderr, "plumb: %s\n", plumb::cli::message_of(e).c_str());
    return static_cast<int>(plumb::cli::exit_code_of(e));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "plumb: internal error: %s\n", e.what());
    return static_cast<int>(plumb::cli::ExitCode::kInternal);
  }
  return 0;
}
