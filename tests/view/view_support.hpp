#pragma once
// Helpers of the live view's tests: a plumb process in the background (its stdin a file or a
// pipe the test writes, its stdout and stderr in files), the page's address read from what
// it prints, and plain HTTP over a loopback socket.

#include <sys/types.h>

#include <string>
#include <vector>

#include "support/test_support.hpp"

namespace plumb::test {

class Background {
 public:
  /// Starts `plumb args...`; stdin from `stdin_path`, or a pipe (write_stdin) when empty.
  Background(const TempDir& dir, const std::vector<std::string>& args,
             const std::string& stdin_path = "");
  ~Background();
  Background(const Background&) = delete;
  Background& operator=(const Background&) = delete;

  /// Writes to the pipe; false when it is closed (the process ended).
  bool write_stdin(const std::string& bytes);
  void close_stdin();
  /// The port of the "view: http://HOST:PORT/" line, waiting up to `timeout_s`; -1 if none.
  int wait_for_port(double timeout_s = 20);
  /// Waits until stdout holds `text` (up to `timeout_s`); false if it never does.
  bool wait_for_output(const std::string& text, double timeout_s);
  /// Sends `sig` and waits for the exit; returns the exit code (128 + signal if killed).
  int stop(int sig);
  /// Waits for the exit up to `timeout_s` (then kills it); the exit code.
  int wait(double timeout_s);
  [[nodiscard]] std::string out() const;
  [[nodiscard]] std::string err() const;

 private:
  pid_t pid_ = -1;
  int stdin_fd_ = -1;
  int exit_code_ = -1;
  std::string out_path_, err_path_;
};

/// `plumb <args>` with its standard input from `stdin_path` (run_cli's is /dev/null).
CliResult run_cli_from(const std::string& args, const std::string& stdin_path);

/// A response: status, headers and body as received (chunked bodies left as sent).
struct HttpReply {
  int status = 0;
  std::string head, body;
};
/// GET `path` from 127.0.0.1:`port` with Connection: close; reads to the end or for at most
/// `timeout_s`.
HttpReply http_get(int port, const std::string& path, double timeout_s = 10);

/// A socket connected to 127.0.0.1:`port` with a receive buffer of `rcvbuf` bytes that has sent
/// GET `path` and reads nothing; closed by the destructor.
class StalledClient {
 public:
  StalledClient(int port, const std::string& path, int rcvbuf = 2048);
  ~StalledClient();
  StalledClient(const StalledClient&) = delete;
  StalledClient& operator=(const StalledClient&) = delete;
  [[nodiscard]] bool connected() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
};

/// The JSON text of a /state reply parsed (JSON is YAML) and a field read by a dotted path.
std::string json_field(const std::string& json, const std::string& dotted);

/// A loopback TCP port held by a listening socket (so a server asked for it finds it in use),
/// released when this goes out of scope.
class HeldPort {
 public:
  HeldPort();
  ~HeldPort();
  HeldPort(const HeldPort&) = delete;
  HeldPort& operator=(const HeldPort&) = delete;
  [[nodiscard]] int port() const { return port_; }

 private:
  int fd_ = -1;
  int port_ = -1;
};

}  // namespace plumb::test
