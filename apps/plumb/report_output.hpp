#pragma once
// --report of `plumb calibrate` and `plumb noise`: the HTML report file, opened (and so
// checked) before the work starts and committed after it, and the command line it records.

#include <CLI/CLI.hpp>
#include <memory>
#include <string>
#include <vector>

#include "plumb/io/atomic_file.hpp"
#include "plumb/report/html_report.hpp"

namespace plumb::cli {

/// Keeps argv for the reports (called by main before parsing).
void remember_command_line(int argc, const char* const* argv);
/// The command line as a shell would take it back, e.g. `plumb calibrate 'my log.csv'`.
const std::string& command_line();

class ReportOutput {
 public:
  /// Adds `--report FILE` to `app`.
  void add_to(CLI::App& app);
  [[nodiscard]] bool wanted() const { return !path_.empty(); }
  [[nodiscard]] const std::string& path() const { return path_; }
  /// Opens the temporary file beside the report (throws InputError naming the path when it
  /// cannot be created, or when it is one of `inputs`); null when no report is wanted. The
  /// temporary file is removed if the file is dropped before write().
  [[nodiscard]] std::unique_ptr<io::AtomicFile> open(const std::vector<std::string>& inputs) const;
  /// Renders `data` into `file` (from open()) and renames it into place.
  void write(std::unique_ptr<io::AtomicFile> file, const report::ReportData& data,
             bool quiet) const;

 private:
  std::string path_;
};

}  // namespace plumb::cli
