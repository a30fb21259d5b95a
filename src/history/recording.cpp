// What the store keeps of a recording: its name, the hash of its bytes, its time and its
// temperature range.

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "history/sha256.hpp"
#include "plumb/core/error.hpp"
#include "plumb/history/store.hpp"

namespace plumb::history {
namespace fs = std::filesystem;

namespace {

// Unix times of 2000-01-01 and 2100-01-01: a first timestamp between them is a clock's.
constexpr double kYear2000 = 946684800.0, kYear2100 = 4102444800.0;

void hash_file(const std::string& path, Sha256& h) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot read it to hash it", path));
  std::string buffer(1 << 20, '\0');
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    h.update(std::string_view(buffer.data(), static_cast<std::size_t>(in.gcount())));
  }
  if (in.bad()) throw InputError(fmt::format("{}: read error while hashing it", path));
}

// A folder (a rosbag2 recording) is hashed file by file, in name order, each name with it.
void hash_path(const std::string& path, Sha256& h) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return hash_file(path, h);
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(path, ec))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    h.update(fs::relative(f, path).generic_string());
    h.update(std::string_view("\0", 1));
    hash_file(f.string(), h);
  }
}

double modified_unix_s(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(fmt::format("{}: cannot read its modification time", path));
  return static_cast<double>(st.st_mtim.tv_sec) + 1e-9 * static_cast<double>(st.st_mtim.tv_nsec);
}

}  // namespace

double recording_time(const io::ImuLog& log, const std::vector<std::string>& files,
                      std::string* source) {
  if (!log.t_s.empty() && !log.timestamps_synthesised && log.t_s.front() > kYear2000 &&
      log.t_s.front() < kYear2100) {
    if (source) *source = "log clock";
    return log.t_s.front();
  }
  if (files.empty()) {  // a stream: the time it was read
    if (source) *source = "read";
    using namespace std::chrono;
    return duration<double>(system_clock::now().time_since_epoch()).count();
  }
  if (source) *source = "file modified";
  return modified_unix_s(files.front());
}

Recording recording_of(const io::ImuLog& log, const std::vector<std::string>& files,
                       const std::string& device) {
  Recording r;
  r.device = device;
  std::string names;
  Sha256 h;
  for (const auto& f : files) {
    if (f.empty() || f == "-") continue;  // standard input: nothing to hash again
    names += (names.empty() ? "" : ",") + f;
    hash_path(f, h);
  }
  r.log_name = names.empty() ? log.source : names;
  r.log_sha256 = names.empty() ? std::string() : h.hex();
  std::vector<std::string> named;
  for (const auto& f : files)
    if (!f.empty() && f != "-") named.push_back(f);
  r.recorded_unix_s = recording_time(log, named, &r.time_source);
  for (double t : log.temp_c)
    if (std::isfinite(t)) {
      r.temp_min_c = std::min(r.temp_min_c.value_or(t), t);
      r.temp_max_c = std::max(r.temp_max_c.value_or(t), t);
    }
  return r;
}

}  // namespace plumb::history
