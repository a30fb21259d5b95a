#include "view/view_support.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <sstream>
#include <thread>

namespace plumb::test {
namespace {

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

int connect_loopback(int port, int rcvbuf) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) return -1;
  if (rcvbuf > 0) ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

bool send_all(int fd, const std::string& s) {
  std::size_t off = 0;
  while (off < s.size()) {
    const ssize_t n = ::send(fd, s.data() + off, s.size() - off, MSG_NOSIGNAL);
    if (n <= 0) return false;
    off += static_cast<std::size_t>(n);
  }
  return true;
}

}  // namespace

Background::Background(const TempDir& dir, const std::vector<std::string>& args,
                       const std::string& stdin_path) {
  static int run = 0;
  out_path_ = dir.path("bg-" + std::to_string(run) + ".out");
  err_path_ = dir.path("bg-" + std::to_string(run++) + ".err");
  int pipe_fds[2] = {-1, -1};
  if (stdin_path.empty() && ::pipe2(pipe_fds, O_CLOEXEC) != 0) return;
  pid_ = ::fork();
  if (pid_ == 0) {
    const int in = stdin_path.empty() ? pipe_fds[0] : ::open(stdin_path.c_str(), O_RDONLY);
    const int out = ::open(out_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(err, 2);
    std::vector<char*> argv;
    std::string exe = PLUMB_CLI;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  if (stdin_path.empty()) {
    ::close(pipe_fds[0]);
    stdin_fd_ = pipe_fds[1];
  }
}

Background::~Background() {
  close_stdin();
  if (pid_ > 0 && exit_code_ < 0) stop(SIGKILL);
}

bool Background::write_stdin(const std::string& bytes) {
  if (stdin_fd_ < 0) return false;
  std::size_t off = 0;
  while (off < bytes.size()) {
    const ssize_t n = ::write(stdin_fd_, bytes.data() + off, bytes.size() - off);
    if (n <= 0) return false;
    off += static_cast<std::size_t>(n);
  }
  return true;
}

void Background::close_stdin() {
  if (stdin_fd_ >= 0) ::close(stdin_fd_);
  stdin_fd_ = -1;
}

bool Background::wait_for_output(const std::string& text, double timeout_s) {
  const double end = now_s() + timeout_s;
  while (now_s() < end) {
    if (out().find(text) != std::string::npos) return true;
    int status = 0;
    if (exit_code_ < 0 && ::waitpid(pid_, &status, WNOHANG) == pid_)
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    if (exit_code_ >= 0) return out().find(text) != std::string::npos;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

int Background::wait_for_port(double timeout_s) {
  if (!wait_for_output("view: http://", timeout_s)) return -1;
  std::smatch m;
  const std::string o = out();
  if (!std::regex_search(o, m, std::regex(R"(view: http://[^ ]*:(\d+)/)"))) return -1;
  return std::stoi(m[1]);
}

int Background::stop(int sig) {
  if (exit_code_ >= 0) return exit_code_;
  ::kill(pid_, sig);
  return wait(30);
}

int Background::wait(double timeout_s) {
  if (exit_code_ >= 0) return exit_code_;
  const double end = now_s() + timeout_s;
  int status = 0;
  while (::waitpid(pid_, &status, WNOHANG) != pid_) {
    if (now_s() > end) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return exit_code_;
}

std::string Background::out() const { return slurp(out_path_); }
std::string Background::err() const { return slurp(err_path_); }

CliResult run_cli_from(const std::string& args, const std::string& stdin_path) {
  TempDir tmp;
  const std::string out = tmp.path("stdout"), err = tmp.path("stderr");
  const std::string cmd =
      std::string(PLUMB_CLI) + " " + args + " >" + out + " 2>" + err + " <" + stdin_path;
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

HttpReply http_get(int port, const std::string& path, double timeout_s) {
  HttpReply r;
  const int fd = connect_loopback(port, 0);
  if (fd < 0) return r;
  send_all(fd, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
  std::string all;
  const double end = now_s() + timeout_s;
  char buf[65536];
  while (now_s() < end) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 50) <= 0) continue;
    const ssize_t n = ::recv(fd, buf, sizeof buf, 0);
    if (n <= 0) break;
    all.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  const auto split = all.find("\r\n\r\n");
  if (split == std::string::npos) return r;
  r.head = all.substr(0, split);
  r.body = all.substr(split + 4);
  std::sscanf(r.head.c_str(), "HTTP/1.%*d %d", &r.status);
  return r;
}

StalledClient::StalledClient(int port, const std::string& path, int rcvbuf)
    : fd_(connect_loopback(port, rcvbuf)) {
  if (fd_ >= 0 && !send_all(fd_, "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n")) {
    ::close(fd_);
    fd_ = -1;
  }
}

StalledClient::~StalledClient() {
  if (fd_ >= 0) ::close(fd_);
}

std::string json_field(const std::string& json, const std::string& dotted) {
  YAML::Node n = YAML::Load(json);
  std::stringstream ss(dotted);
  std::string key;
  while (std::getline(ss, key, '.')) {
    // reset(), not `=`: a yaml-cpp node's assignment writes into the node it refers to.
    if (!key.empty() && std::isdigit(static_cast<unsigned char>(key[0])))
      n.reset(n[std::stoi(key)]);
    else
      n.reset(n[key]);
  }
  return n.IsScalar() ? n.as<std::string>() : YAML::Dump(n);
}

HeldPort::HeldPort() : fd_(::socket(AF_INET, SOCK_STREAM, 0)) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) != 0 ||
      ::listen(fd_, 1) != 0)
    return;  // port_ stays -1: the caller's check fails
  socklen_t len = sizeof a;
  if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len) == 0) port_ = ntohs(a.sin_port);
}

HeldPort::~HeldPort() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace plumb::test
