// Reading the store: sessions with their calibration and parameter groups.

#include <fmt/format.h>

#include "history/sqlite_db.hpp"
#include "history/store_impl.hpp"
#include "plumb/core/error.hpp"
#include "plumb/history/store.hpp"
#include "plumb/io/calibration_file.hpp"

namespace plumb::history {
namespace {

constexpr const char* kSessionColumns =
    "SELECT id, device, recorded_unix_s, time_source, added_unix_s, log_name, log_sha256, "
    "temp_min_c, temp_max_c, status, reason, plumb_version, calibration_yaml FROM sessions ";

Session session_of(const Stmt& s, const std::string& path) {
  Session out;
  out.id = s.integer(0);
  Recording& r = out.recording;
  r.device = s.text(1);
  r.recorded_unix_s = s.real(2);
  r.time_source = s.text(3);
  out.added_unix_s = s.real(4);
  r.log_name = s.text(5);
  r.log_sha256 = s.text(6);
  r.temp_min_c = s.maybe_real(7);
  r.temp_max_c = s.maybe_real(8);
  out.refused = s.text(9) == "refused";
  out.reason = s.text(10);
  out.plumb_version = s.text(11);
  if (!out.refused)
    out.calibration =
        io::parse_calibration(s.text(12), fmt::format("{}: session {}", path, out.id));
  return out;
}

ParameterGroup* find_group(Session& session, const std::string& name) {
  for (auto& g : session.groups)
    if (g.name == name) return &g;
  return nullptr;
}

void read_groups(const Db& db, Session& session) {
  Stmt p(db,
         "SELECT grp, k, name, unit, value FROM parameters WHERE session_id = ? ORDER BY rowid");
  p.bind(1, session.id);
  while (p.step("cannot read the session's parameters")) {
    const std::string grp = p.text(0);
    if (session.groups.empty() || session.groups.back().name != grp)
      session.groups.push_back({grp, p.text(3), {}, {}, {}});
    auto& g = session.groups.back();
    g.names.push_back(p.text(2));
    g.value.conservativeResize(static_cast<Eigen::Index>(g.names.size()));
    g.value[g.value.size() - 1] = p.real(4);
  }
  for (auto& g : session.groups)
    g.covariance = Eigen::MatrixXd::Zero(g.value.size(), g.value.size());
  Stmt c(db, "SELECT grp, i, j, value FROM covariances WHERE session_id = ?");
  c.bind(1, session.id);
  while (c.step("cannot read the session's covariances")) {
    ParameterGroup* g = find_group(session, c.text(0));
    const auto i = c.integer(1), j = c.integer(2), n = g ? g->value.size() : 0;
    if (i < 0 || j < 0 || i >= n || j >= n) db.fail("a covariance entry outside its group");
    g->covariance(i, j) = g->covariance(j, i) = c.real(3);
  }
}

std::vector<Session> read_sessions(const Db& db, Stmt& s) {
  std::vector<Session> out;
  while (s.step("cannot read the sessions")) out.push_back(session_of(s, db.path()));
  for (auto& session : out) read_groups(db, session);
  return out;
}

}  // namespace

std::vector<std::string> Store::devices() const {
  Stmt s(impl_->db, "SELECT DISTINCT device FROM sessions ORDER BY device");
  std::vector<std::string> out;
  while (s.step("cannot read the devices")) out.push_back(s.text(0));
  return out;
}

std::vector<Session> Store::sessions(const std::string& device) const {
  const std::string order = "ORDER BY recorded_unix_s, id";
  Stmt s(impl_->db, kSessionColumns + (device.empty() ? order : "WHERE device = ? " + order));
  if (!device.empty()) s.bind(1, device);
  return read_sessions(impl_->db, s);
}

Session Store::session(std::int64_t id) const {
  Stmt s(impl_->db, kSessionColumns + std::string("WHERE id = ?"));
  s.bind(1, id);
  auto found = read_sessions(impl_->db, s);
  if (found.empty()) throw InputError(fmt::format("{}: no session {}", path(), id));
  return std::move(found.front());
}

std::optional<Session> Store::for_time(const std::string& device, double unix_s) const {
  Stmt s(impl_->db, kSessionColumns +
                        std::string("WHERE device = ? AND status = 'ok' AND recorded_unix_s <= ? "
                                    "ORDER BY recorded_unix_s DESC, id DESC LIMIT 1"));
  s.bind(1, device).bind(2, unix_s);
  auto found = read_sessions(impl_->db, s);
  if (found.empty()) return std::nullopt;
  return std::move(found.front());
}

}  // namespace plumb::history
