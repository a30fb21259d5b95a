// plumb apply: a log run through a calibration file.

#include <fmt/format.h>
#include <unistd.h>

#include <memory>

#include "commands.hpp"
#include "common.hpp"
#include "plumb/io/calibration_file.hpp"
#include "plumb/io/corrected_log.hpp"

namespace plumb::cli {
namespace {

struct ApplyArgs {
  std::string calibration, log, output;
  io::ApplyOptions options;
  bool quiet = false;
};

void run(const ApplyArgs& a) {
  check_files({a.calibration, a.log}, {{"the corrected log", a.output}});
  const auto cal = io::read_calibration(a.calibration);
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
  sub->add_option("calibration", a->calibration, "Calibration file (YAML)")->required();
  sub->add_option("log", a->log, "Log to correct (any layout plumb reads)")->required();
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
