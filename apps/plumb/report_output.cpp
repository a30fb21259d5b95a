#include "report_output.hpp"

#include <fmt/format.h>

#include "common.hpp"

namespace plumb::cli {
namespace {

std::string& stored_command_line() {
  static std::string line;
  return line;
}

std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && s.find_first_not_of(
                                       "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                       "0123456789_./:=,+-^@%") == std::string::npos;
  if (plain) return s;
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void remember_command_line(int argc, const char* const* argv) {
  std::string& line = stored_command_line();
  line.clear();
  for (int i = 0; i < argc; ++i) {
    if (i > 0) line += ' ';
    line += shell_quote(argv[i]);
  }
}

const std::string& command_line() { return stored_command_line(); }

void ReportOutput::add_to(CLI::App& app) {
  app.add_option("--report", path_,
                 "Write an HTML report (self-contained: plots, parameters, warnings; opens "
                 "offline in any browser)");
}

std::unique_ptr<io::AtomicFile> ReportOutput::open(const std::vector<std::string>& inputs) const {
  if (!wanted()) return nullptr;
  return std::make_unique<io::AtomicFile>(path_, inputs);
}

void ReportOutput::write(std::unique_ptr<io::AtomicFile> file, const report::ReportData& data,
                         bool quiet) const {
  if (!file) return;
  file->write(report::render_html(data));
  file->commit();
  note(quiet, fmt::format("wrote {} (report)", path_));
}

}  // namespace plumb::cli
