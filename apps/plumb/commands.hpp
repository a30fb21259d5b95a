#pragma once
// One function per subcommand: it adds the subcommand to the app and sets its callback.

#include <CLI/CLI.hpp>

namespace plumb::cli {

void add_calibrate(CLI::App& app);
void add_apply(CLI::App& app);
void add_compare(CLI::App& app);
void add_inspect(CLI::App& app);
void add_export(CLI::App& app);
void add_simulate(CLI::App& app);
void add_record(CLI::App& app);
void add_noise(CLI::App& app);
void add_simulate_still(CLI::App& app);
void add_plan(CLI::App& app);
void add_track(CLI::App& app);
void add_history(CLI::App& app);
void add_thermal(CLI::App& app);
void add_view(CLI::App& app);

}  // namespace plumb::cli
