// rosbag2: a folder with metadata.yaml and its storage files (.db3 sqlite3 or .mcap), or
// those files alone (a recording that crashed before writing metadata.yaml), or one bare
// .db3. SQLite is opened read-only and immutable, so reading never creates -wal or -shm
// files beside an input (a plain read-only open of a WAL database would).

#include <fmt/format.h>
#include <sqlite3.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <filesystem>
#include <map>

#include "io/bag/bag_stream.hpp"
#include "io/yaml_checks.hpp"
#include "plumb/core/error.hpp"
#include "plumb/io/text_file.hpp"

namespace plumb::io::bag {
namespace {

namespace fs = std::filesystem;

// `file:` URI of a path, with the characters a URI gives meaning to escaped.
std::string file_uri(const std::string& path) {
  const std::string abs = fs::absolute(path).string();
  std::string uri = "file:";
  for (unsigned char ch : abs) {
    if (ch == '%' || ch == '?' || ch == '#' || ch < 0x20 || ch >= 0x7F)
      uri += fmt::format("%{:02X}", ch);
    else
      uri += static_cast<char>(ch);
  }
  return uri + "?immutable=1";
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& sql) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &s_, nullptr) != SQLITE_OK) s_ = nullptr;
  }
  ~Statement() { sqlite3_finalize(s_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  [[nodiscard]] bool ok() const { return s_ != nullptr; }
  bool step() { return s_ && sqlite3_step(s_) == SQLITE_ROW; }
  [[nodiscard]] std::string text(int col) const {
    const auto* t = sqlite3_column_text(s_, col);
    return t ? std::string(reinterpret_cast<const char*>(t)) : std::string();
  }
  [[nodiscard]] std::int64_t integer(int col) const { return sqlite3_column_int64(s_, col); }
  [[nodiscard]] std::string_view blob(int col) const {
    const void* b = sqlite3_column_blob(s_, col);
    const int n = sqlite3_column_bytes(s_, col);
    return b ? std::string_view(static_cast<const char*>(b), static_cast<std::size_t>(n))
             : std::string_view();
  }
  sqlite3_stmt* get() { return s_; }

 private:
  sqlite3_stmt* s_ = nullptr;
};

class SqliteStream : public MessageStream {
 public:
  explicit SqliteStream(const std::string& path) : path_(path) {
    std::error_code ec;
    size_ = fs::file_size(path, ec);
    if (sqlite3_open_v2(file_uri(path).c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                        nullptr) != SQLITE_OK)
      fail("cannot open it as an SQLite database");
    read_topics();
    query_ = std::make_unique<Statement>(
        db_, "SELECT topic_id, timestamp, data FROM messages ORDER BY timestamp, id");
    if (!query_->ok()) fail("no messages table (not a rosbag2 database)");
    if (fs::exists(path + "-wal", ec) && fs::file_size(path + "-wal", ec) > 0)
      damage_ = fmt::format(
          "{}: a write-ahead log ({}-wal) lies beside it: the recording was not closed, and "
          "the messages only in that log are not read (the input is never modified)",
          path, fs::path(path).filename().string());
  }
  ~SqliteStream() override {
    query_.reset();
    sqlite3_close(db_);
  }
  SqliteStream(const SqliteStream&) = delete;
  SqliteStream& operator=(const SqliteStream&) = delete;

  bool next(Message& m) override {
    for (;;) {
      const int r = sqlite3_step(query_->get());
      if (r == SQLITE_DONE) return false;
      if (r != SQLITE_ROW) {
        if (damage_.empty())
          damage_ = fmt::format("{}: the database is damaged ({}); read the {} messages before it",
                                path_, sqlite3_errmsg(db_), messages_);
        return false;
      }
      const auto t = topics_.find(query_->integer(0));
      if (t == topics_.end()) continue;
      m.connection = t->second;
      m.receive_ns = query_->integer(1);
      m.data = query_->blob(2);
      m.index = messages_++;
      return true;
    }
  }
  std::vector<Connection> catalog() override { return connections_; }
  [[nodiscard]] std::uint64_t bytes_read() const override {
    return total_ > 0 ? size_ * messages_ / total_ : 0;
  }
  [[nodiscard]] std::uint64_t total_bytes() const override { return size_; }
  [[nodiscard]] std::string describe() const override {
    return fmt::format("rosbag2 sqlite3 (schema {})", schema_);
  }

 private:
  [[noreturn]] void fail(const std::string& what) {
    const std::string msg =
        fmt::format("{}: {}{}", path_, what, db_ ? fmt::format(" ({})", sqlite3_errmsg(db_)) : "");
    query_.reset();
    sqlite3_close(db_);
    db_ = nullptr;
    throw InputError(msg);
  }
  void read_topics();

  std::string path_;
  std::uint64_t size_ = 0, total_ = 0, messages_ = 0;
  sqlite3* db_ = nullptr;
  std::unique_ptr<Statement> query_;
  std::map<std::int64_t, std::size_t> topics_;
  std::string schema_ = "1";
};

void SqliteStream::read_topics() {
  bool has_qos = false, has_schema = false, has_definitions = false;
  {
    Statement cols(db_, "PRAGMA table_info(topics)");
    while (cols.step()) has_qos = has_qos || cols.text(1) == "offered_qos_profiles";
    Statement tables(db_, "SELECT name FROM sqlite_master WHERE type='table'");
    if (!tables.ok()) fail("cannot read it as an SQLite database");
    while (tables.step()) {
      has_schema = has_schema || tables.text(0) == "schema";
      has_definitions = has_definitions || tables.text(0) == "message_definitions";
    }
  }
  if (has_schema) {
    Statement v(db_, "SELECT schema_version FROM schema");
    schema_ = v.step() ? std::to_string(v.integer(0)) : "?";
  } else {
    schema_ = has_qos ? "2" : "1";
  }
  std::map<std::string, std::string> definitions;  // type -> ros2msg text
  if (has_definitions) {
    Statement d(db_,
                "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions");
    while (d.step())
      if (d.text(1) == "ros2msg") definitions[d.text(0)] = d.text(2);
  }
  Statement t(db_, "SELECT id, name, type, serialization_format FROM topics");
  if (!t.ok()) fail("no topics table (not a rosbag2 database)");
  while (t.step()) {
    Connection c;
    c.topic = t.text(1);
    c.type = t.text(2);
    c.encoding_name = t.text(3);
    c.encoding = c.encoding_name == "cdr" ? Encoding::kCdr : Encoding::kOther;
    if (auto d = definitions.find(c.type); d != definitions.end()) c.definition = d->second;
    topics_[t.integer(0)] = add_connection(std::move(c));
  }
  Statement n(db_, "SELECT count(*) FROM messages");
  if (n.step()) total_ = static_cast<std::uint64_t>(n.integer(0));
}

// The storage files of a folder, one after another, their connections merged by topic.
class ChainStream : public MessageStream {
 public:
  explicit ChainStream(std::vector<std::string> files) : files_(std::move(files)) {}
  bool next(Message& m) override {
    for (;;) {
      if (!cur_) {
        if (at_ == files_.size()) return false;
        cur_ = open_stream(files_[at_++]);
        map_.clear();
      }
      if (cur_->next(m)) {
        m.connection = map(m.connection);
        m.index = messages_++;
        return true;
      }
      done_bytes_ += cur_->total_bytes();
      if (!cur_->damage().empty()) {
        damage_ = cur_->damage();
        at_ = files_.size();
      }
      kind_ = cur_->describe();
      cur_.reset();
    }
  }
  std::vector<Connection> catalog() override {
    std::vector<Connection> all;
    for (const auto& f : files_)
      for (auto& c : open_stream(f)->catalog())
        if (std::none_of(all.begin(), all.end(), [&](auto& a) { return a.topic == c.topic; }))
          all.push_back(std::move(c));
    return all;
  }
  [[nodiscard]] std::uint64_t bytes_read() const override {
    return done_bytes_ + (cur_ ? cur_->bytes_read() : 0);
  }
  [[nodiscard]] std::uint64_t total_bytes() const override {
    std::uint64_t n = 0;
    std::error_code ec;
    for (const auto& f : files_) n += fs::file_size(f, ec);
    return n;
  }
  [[nodiscard]] std::string describe() const override {
    return fmt::format("rosbag2 folder, {} file{}: {}", files_.size(),
                       files_.size() == 1 ? "" : "s", cur_ ? cur_->describe() : kind_);
  }

 private:
  std::size_t map(std::size_t inner) {
    if (auto it = map_.find(inner); it != map_.end()) return it->second;
    const Connection& c = cur_->connections()[inner];
    std::size_t k = 0;
    while (k < connections_.size() && connections_[k].topic != c.topic) ++k;
    if (k == connections_.size()) add_connection(c);
    map_[inner] = k;
    return k;
  }
  std::vector<std::string> files_;
  std::size_t at_ = 0;
  std::unique_ptr<MessageStream> cur_;
  std::map<std::size_t, std::size_t> map_;
  std::uint64_t messages_ = 0, done_bytes_ = 0;
  std::string kind_;
};

// The trailing number of a storage file's stem (`bag_0.db3` -> 0), for their order.
long split_index(const fs::path& p) {
  const std::string s = p.stem().string();
  const auto us = s.find_last_of('_');
  if (us == std::string::npos) return -1;
  try {
    return std::stol(s.substr(us + 1));
  } catch (...) {
    return -1;
  }
}

std::vector<std::string> files_from_metadata(const fs::path& dir) {
  const std::string meta = (dir / "metadata.yaml").string();
  // A bag's metadata is a few kB; its aliases are refused before anything walks it.
  const std::string text =
      io::read_text_file(meta, io::kMaxSmallFileBytes, "a rosbag2 metadata file");
  io::detail::refuse_aliases(text, meta);
  YAML::Node info;
  try {
    info = YAML::Load(text)["rosbag2_bagfile_information"];
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: not YAML: {}", meta, e.what()));
  }
  if (!info || !info.IsMap())
    throw InputError(fmt::format("{}: no rosbag2_bagfile_information", meta));
  try {
    const std::string compression = info["compression_format"].as<std::string>("");
    if (!compression.empty())
      throw InputError(fmt::format(
          "{}: the bag is compressed ({}, mode {}); plumb reads uncompressed rosbag2 bags "
          "(`ros2 bag convert` writes one)",
          meta, compression, info["compression_mode"].as<std::string>("?")));
    std::vector<std::string> files;
    for (const auto& f : info["relative_file_paths"]) {
      const fs::path p = dir / f.as<std::string>();
      if (!fs::exists(p))
        throw InputError(fmt::format("{}: lists {}, which is not there", meta, p.string()));
      files.push_back(p.string());
    }
    return files;
  } catch (const YAML::Exception& e) {
    throw InputError(fmt::format("{}: {}", meta, e.what()));
  }
}

}  // namespace

std::unique_ptr<MessageStream> open_sqlite(const std::string& path) {
  return std::make_unique<SqliteStream>(path);
}

std::unique_ptr<MessageStream> open_rosbag2_folder(const std::string& path) {
  const fs::path dir(path);
  std::vector<std::string> files;
  if (fs::exists(dir / "metadata.yaml")) {
    files = files_from_metadata(dir);
  } else {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().extension() == ".db3" || e.path().extension() == ".mcap")
        found.push_back(e.path());
    std::sort(found.begin(), found.end(), [](const fs::path& a, const fs::path& b) {
      return std::pair(split_index(a), a.string()) < std::pair(split_index(b), b.string());
    });
    for (const auto& f : found) files.push_back(f.string());
  }
  if (files.empty())
    throw InputError(fmt::format("{}: a rosbag2 folder without storage files", path));
  return std::make_unique<ChainStream>(std::move(files));
}

}  // namespace plumb::io::bag
