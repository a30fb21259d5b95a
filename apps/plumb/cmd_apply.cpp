// plumb apply: a log run through a calibration file.

#include <fmt/format.h>
#include <unistd.h>

#include <memory>
#include <utility>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/history/store.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/corrected_log.hpp"
#include "stored_calibration.hpp"

namespace plumb::cli {
namespace {

struct ApplyArgs {
  std::string calibration, log, output;
  io::ApplyOptions options;
  bool quiet = false;
  StoreChoice store;  // --store/--device/--session instead of a calibration file
};

void run(ApplyArgs a) {
  // With --store the one positional is the log.
  if (!a.store.path.empty()) {
    if (!a.log.empty())
      throw CLI::ValidationError("--store",
                                 "takes the calibration from the store: give the log only");
    a.log = std::exchange(a.calibration, std::string());
  } else if (a.calibration.empty() || a.log.empty()) {
    throw CLI::RequiredError("log (or --store with the log alone)");
  }
  check_files({a.calibration, a.log, a.store.path}, {{"the corrected log", a.output}});
  const auto cal = a.store.path.empty()
                       ? io::read_calibration(a.calibration)
                       : a.store.calibration_for_log(a.log, a.options.read, a.quiet);
  io::ApplyOptions o = a.options;
  const bool tty = isatty(STDERR_FILENO) != 0;
  if (!a.quiet && tty)
    o.progress = [](std::uint64_t done, std::uint64_t total) {
      if (total > 0)
        std::fprintf(stderr, "\rapply: %5.1f %% of %.1f MB",
                     100.0 * static_cast<double>(done) / static_cast<double>(total),
                     static_cast<double>(total) / 1e6);
    };
  const auto stats = io::apply_calibration(cal, a.log, a.output, o);
  if (!a.quiet && tty) std::fprintf(stderr, "\n");
  for (const auto& n : stats.notes) note(a.quiet, n);
  note(a.quiet, fmt::format("wrote {} ({} rows)", a.output, stats.rows));
}

}  // namespace

void add_apply(CLI::App& app) {
  auto a = std::make_shared<ApplyArgs>();
  auto* sub = app.add_subcommand("apply", "Write a log with its sensors run through a calibration");
  sub->add_option("calibration", a->calibration, "Calibration file (YAML); with --store, none");
  sub->add_option("log", a->log, "Log to correct (any layout plumb reads)");
  a->store.add_to(*sub, "the latest session recorded before the log");
  sub->add_option("-o,--output", a->output,
                  "Corrected log to write (CSV; from a bag, .mcap writes a corrected MCAP)")
      ->required();
  add_layout_flags(*sub, a->options.read, false);
  add_bag_flags(*sub, a->options.read);
  sub->add_flag("--skip-bad-rows", a->options.read.skip_bad_rows,
                "Skip malformed rows with a counted warning");
  sub->add_flag("-q,--quiet", a->quiet, "Print nothing");
  sub->callback([a] { run(*a); });
}

}  // namespace plumb::cli
