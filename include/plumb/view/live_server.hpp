#pragma once
/// @file
/// The live page's HTTP server: `/` the page (static files built into the library),
/// `/state` the latest state's JSON, `/events` each new state as a Server-Sent Event, and
/// `/report` the HTML report once there is one; any other path is 404.
///
/// The recorder never waits for a browser: publish() swaps the latest JSON into a slot
/// under a mutex and returns; each client is served by its own thread, which reads that slot
/// and writes to its socket with a write timeout, so a client that stops reading holds only
/// its own thread, and only until the timeout closes it.
///
///     view::LiveServer server({});              // 127.0.0.1, a free port
///     std::cout << server.url() << "\n";
///     while (recording) server.publish(view::to_json(state));

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace plumb::view {

/// An address and port to listen on, from "ADDR:PORT", "ADDR", ":PORT" or "PORT" (port 0:
/// a free one); an IPv6 address in brackets, "[::1]:8080".
struct Endpoint {
  std::string host = "127.0.0.1";
  int port = 0;
};
/// Throws InputError naming `text` when it is not one of those forms or the port is outside
/// 0..65535.
Endpoint parse_endpoint(std::string_view text);
/// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback(std::string_view host);

struct ServerOptions {
  Endpoint endpoint;
  /// Listen on an address that is not loopback (other machines can then see the page).
  bool allow_any = false;
  double push_hz = 5.0;          ///< Server-Sent Events: at most this many states a second
  double write_timeout_s = 5.0;  ///< a client not reading for this long is dropped [s]
  /// With a replay: the state at log time t [s] (`/state?t=12.5`); none while recording.
  std::function<std::string(double t_s)> state_at;
};

class LiveServer {
 public:
  /// Binds and starts serving. Throws InputError: a host not loopback without allow_any, or
  /// an address that cannot be bound ("127.0.0.1:8080 is in use"), each in one line.
  explicit LiveServer(ServerOptions options);
  ~LiveServer();
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;

  [[nodiscard]] int port() const;
  /// "http://127.0.0.1:PORT/".
  [[nodiscard]] std::string url() const;

  /// The latest state's JSON (view::to_json); never blocks on a client.
  void publish(std::string json);
  /// The HTML report `/report` serves from now on.
  void set_report(std::string html);
  /// Clients served since the start (each request counts once) [1].
  [[nodiscard]] std::size_t requests() const;
  /// Stops listening and ends every client's stream; called by the destructor.
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace plumb::view
