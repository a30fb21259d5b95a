#include "plumb/view/live_server.hpp"

#include <arpa/inet.h>
#include <fmt/format.h>
#include <httplib.h>
#include <netdb.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <list>
#include <mutex>
#include <thread>

#include "plumb/core/error.hpp"
#include "plumb/view/page_files.hpp"

namespace plumb::view {
namespace {

// One thread per connection (httplib's pool would hold a Server-Sent Events client in one of
// its few workers for as long as the page is open, and queue the others behind it). The
// threads that ended are joined at the next connection; shutdown() joins the rest.
class ThreadPerClient : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override {
    std::lock_guard<std::mutex> lock(mutex_);
    reap();
    workers_.emplace_back();
    Worker& w = workers_.back();
    w.thread = std::thread([fn = std::move(fn), &w] {
      fn();
      w.done = true;
    });
  }
  void shutdown() override {
    std::lock_guard<std::mutex> lock(mutex_);
    for (Worker& w : workers_) w.thread.join();
    workers_.clear();
  }

 private:
  struct Worker {
    std::thread thread;
    std::atomic<bool> done{false};
  };
  void reap() {
    for (auto it = workers_.begin(); it != workers_.end();)
      if (it->done) {
        it->thread.join();
        it = workers_.erase(it);
      } else {
        ++it;
      }
  }
  std::mutex mutex_;
  std::list<Worker> workers_;  // a list: a worker's address is stable while its thread runs
};

// Why `host:port` cannot be bound, from the system (httplib only says that it failed).
std::string bind_error(const std::string& host, int port) {
  addrinfo hints{}, *res = nullptr;
  hints.ai_family = AF_UNSPEC;
  hints.ai_socktype = SOCK_STREAM;
  hints.ai_flags = AI_PASSIVE;
  const std::string service = std::to_string(port);
  if (const int rc = ::getaddrinfo(host.c_str(), service.c_str(), &hints, &res); rc != 0)
    return ::gai_strerror(rc);
  std::string why = "cannot be bound";
  const int fd = ::socket(res->ai_family, res->ai_socktype, res->ai_protocol);
  if (fd >= 0) {
    const int yes = 1;
    ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd, res->ai_addr, res->ai_addrlen) != 0)
      why = errno == EADDRINUSE ? "is in use" : std::strerror(errno);
    ::close(fd);
  }
  ::freeaddrinfo(res);
  return why;
}

std::string shown(const Endpoint& e) {
  return e.host.find(':') != std::string::npos ? fmt::format("[{}]:{}", e.host, e.port)
                                               : fmt::format("{}:{}", e.host, e.port);
}

// A JSON text as one Server-Sent Event: each of its lines a `data:` field.
std::string sse_event(const std::string& json) {
  std::string e = "data: ";
  for (const char c : json) e += c == '\n' ? std::string("\ndata: ") : std::string(1, c);
  return e + "\n\n";
}

}  // namespace

Endpoint parse_endpoint(std::string_view text) {
  const auto bad = [&](const char* why) {
    return InputError(fmt::format("--view {}: {} (expected ADDR:PORT, ADDR, :PORT or PORT)",
                                  std::string(text), why));
  };
  Endpoint e;
  std::string host(text), port;
  if (!host.empty() && host.front() == '[') {
    const auto close = host.find(']');
    if (close == std::string::npos) throw bad("an IPv6 address without its ']'");
    port = host.substr(close + 1);
    host = host.substr(1, close - 1);
    if (!port.empty() && port.front() != ':') throw bad("text after the ']'");
    if (!port.empty()) port.erase(0, 1);
  } else if (const auto colon = host.rfind(':'); colon != std::string::npos) {
    if (host.find(':') != colon) throw bad("an IPv6 address must be in brackets");
    port = host.substr(colon + 1);
    host = host.substr(0, colon);
  } else if (!host.empty() && host.find_first_not_of("0123456789") == std::string::npos) {
    port = host;
    host.clear();
  }
  if (!host.empty()) e.host = host;
  if (!port.empty()) {
    if (port.size() > 5 || port.find_first_not_of("0123456789") != std::string::npos)
      throw bad("the port is not a number");
    e.port = std::stoi(port);
    if (e.port > 65535) throw bad("the port is above 65535");
  }
  return e;
}

bool is_loopback(std::string_view host) {
  if (host == "localhost" || host == "::1") return true;
  in_addr a{};
  if (::inet_pton(AF_INET, std::string(host).c_str(), &a) == 1)
    return (ntohl(a.s_addr) >> 24) == 127;
  return false;
}

struct LiveServer::Impl {
  ServerOptions options;
  httplib::Server server;
  std::thread listener;
  int port = 0;

  std::mutex mutex;  // guards the slots below; held only to copy or swap a string
  std::condition_variable changed;
  std::string state = "{}\n";
  std::uint64_t version = 0;
  std::string report;
  bool stopping = false;
  std::atomic<std::size_t> requests{0};

  void routes();
  void serve_events(httplib::Response& res);
};

void LiveServer::Impl::routes() {
  server.Get("/", [this](const httplib::Request&, httplib::Response& res) {
    const PageFile* f = page_file("index.html");
    res.set_content(std::string(f->bytes), std::string(f->content_type));
  });
  server.Get(R"(/(live\.js|live\.css))",
             [this](const httplib::Request& req, httplib::Response& res) {
               const PageFile* f = page_file(req.matches[1].str());
               res.set_content(std::string(f->bytes), std::string(f->content_type));
             });
  server.Get("/state", [this](const httplib::Request& req, httplib::Response& res) {
    res.set_header("Cache-Control", "no-store");
    if (req.has_param("t") && options.state_at) {
      char* end = nullptr;
      const std::string t = req.get_param_value("t");
      const double v = std::strtod(t.c_str(), &end);
      if (t.empty() || *end != '\0' || !std::isfinite(v)) {
        res.status = 400;
        res.set_content("t: expected a time in seconds\n", "text/plain");
        return;
      }
      res.set_content(options.state_at(v), "application/json");
      return;
    }
    std::lock_guard<std::mutex> lock(mutex);
    res.set_content(state, "application/json");
  });
  server.Get("/events",
             [this](const httplib::Request&, httplib::Response& res) { serve_events(res); });
  server.Get("/report", [this](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lock(mutex);
    if (report.empty()) {
      res.status = 404;
      res.set_content("no report yet: the recording is not calibrated\n", "text/plain");
      return;
    }
    res.set_content(report, "text/html; charset=utf-8");
  });
  server.set_logger([this](const httplib::Request&, const httplib::Response&) { ++requests; });
  // An unknown path keeps httplib's 404 status with a line saying so.
  server.set_error_handler([](const httplib::Request& req, httplib::Response& res) {
    if (res.status == 404) res.set_content("not found: " + req.path + "\n", "text/plain");
  });
}

// Each client's own loop, on its own thread: wait for a state newer than the one sent (or a
// second, for a comment that tells a closed socket), send it, at most push_hz a second.
void LiveServer::Impl::serve_events(httplib::Response& res) {
  res.set_header("Cache-Control", "no-store");
  const auto gap = std::chrono::duration<double>(1.0 / std::max(0.1, options.push_hz));
  auto sent = std::make_shared<std::uint64_t>(0);
  res.set_chunked_content_provider("text/event-stream", [this, gap, sent](std::size_t,
                                                                          httplib::DataSink& sink) {
    std::string event;
    {
      std::unique_lock<std::mutex> lock(mutex);
      changed.wait_for(lock, std::chrono::seconds(1), [&] { return stopping || version != *sent; });
      if (stopping) {
        sink.done();
        return true;
      }
      event = version != *sent ? sse_event(state) : std::string(": waiting\n\n");
      *sent = version;
    }
    if (!sink.write(event.data(), event.size())) return false;
    std::this_thread::sleep_for(gap);
    return true;
  });
}

LiveServer::LiveServer(ServerOptions options) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.options = std::move(options);
  const Endpoint& e = m.options.endpoint;
  if (!m.options.allow_any && !is_loopback(e.host))
    throw InputError(fmt::format(
        "--view {}: not a loopback address; pass --view-any to serve other machines too",
        shown(e)));
  m.server.new_task_queue = [] { return new ThreadPerClient; };
  // SO_REUSEADDR only: httplib's default adds SO_REUSEPORT, which would let a second server
  // share a port already serving.
  m.server.set_socket_options([](socket_t sock) {
    const int yes = 1;
    ::setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  const auto timeout = std::chrono::duration<double>(m.options.write_timeout_s);
  m.server.set_write_timeout(std::chrono::duration_cast<std::chrono::microseconds>(timeout));
  m.server.set_keep_alive_timeout(2);
  m.routes();
  if (e.port == 0) {
    m.port = m.server.bind_to_any_port(e.host);
    if (m.port < 0) throw InputError(fmt::format("--view {}: {}", shown(e), bind_error(e.host, 0)));
  } else {
    if (!m.server.bind_to_port(e.host, e.port))
      throw InputError(fmt::format("--view {}: {}", shown(e), bind_error(e.host, e.port)));
    m.port = e.port;
  }
  m.listener = std::thread([&m] { m.server.listen_after_bind(); });
}

LiveServer::~LiveServer() { stop(); }

int LiveServer::port() const { return impl_->port; }

std::string LiveServer::url() const {
  return fmt::format("http://{}/", shown({impl_->options.endpoint.host, impl_->port}));
}

void LiveServer::publish(std::string json) {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->state.swap(json);
    ++impl_->version;
  }
  impl_->changed.notify_all();
}

void LiveServer::set_report(std::string html) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->report = std::move(html);
}

std::size_t LiveServer::requests() const { return impl_->requests; }

void LiveServer::stop() {
  Impl& m = *impl_;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    if (m.stopping) return;
    m.stopping = true;
  }
  m.changed.notify_all();
  m.server.stop();
  if (m.listener.joinable()) m.listener.join();
}

}  // namespace plumb::view
