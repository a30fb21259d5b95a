#include "plumb/capture/serial_port.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <utility>

#include "plumb/core/error.hpp"

namespace plumb::capture {
namespace {

struct BaudEntry {
  int baud;
  speed_t speed;
};

constexpr BaudEntry kBauds[] = {
    {1200, B1200},       {2400, B2400},   {4800, B4800},     {9600, B9600},     {19200, B19200},
    {38400, B38400},     {57600, B57600}, {115200, B115200}, {230400, B230400},
#ifdef B460800
    {460800, B460800},
#endif
#ifdef B500000
    {500000, B500000},
#endif
#ifdef B921600
    {921600, B921600},
#endif
#ifdef B1000000
    {1000000, B1000000},
#endif
#ifdef B2000000
    {2000000, B2000000},
#endif
};

bool speed_of(int baud, speed_t& out) {
  for (const auto& e : kBauds)
    if (e.baud == baud) {
      out = e.speed;
      return true;
    }
  return false;
}

}  // namespace

FdReader::FdReader(int fd, bool owns, std::string name)
    : fd_(fd), owns_(owns), name_(std::move(name)) {}

FdReader::~FdReader() {
  if (owns_ && fd_ >= 0) ::close(fd_);
}

FdReader::FdReader(FdReader&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      owns_(std::exchange(other.owns_, false)),
      closed_(other.closed_),
      name_(std::move(other.name_)) {}

FdReader& FdReader::operator=(FdReader&& other) noexcept {
  if (this != &other) {
    if (owns_ && fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    owns_ = std::exchange(other.owns_, false);
    closed_ = other.closed_;
    name_ = std::move(other.name_);
  }
  return *this;
}

ReadResult FdReader::read_some(char* buffer, std::size_t capacity, int timeout_ms) {
  PLUMB_ENSURE(fd_ >= 0 && capacity > 0, "FdReader::read_some: no descriptor or no room");
  if (closed_) return {ReadStatus::kClosed, 0};
  pollfd p{fd_, POLLIN, 0};
  int ready;
  do {
    ready = ::poll(&p, 1, timeout_ms);
  } while (ready < 0 && errno == EINTR);
  if (ready < 0) throw InputError(fmt::format("{}: poll: {}", name_, std::strerror(errno)));
  if (ready == 0) return {ReadStatus::kTimeout, 0};
  // Read even on POLLHUP: bytes that arrived before the hang-up come first, then 0 or EIO.
  while (true) {
    const ssize_t got = ::read(fd_, buffer, capacity);
    if (got > 0) return {ReadStatus::kData, static_cast<std::size_t>(got)};
    if (got == 0) break;
    if (errno == EINTR) continue;
    if (errno == EAGAIN || errno == EWOULDBLOCK) {
      if ((p.revents & (POLLHUP | POLLERR | POLLNVAL)) != 0) break;
      return {ReadStatus::kTimeout, 0};
    }
    if (errno == EIO || errno == ENXIO || errno == ENODEV) break;  // hang-up, device gone
    throw InputError(fmt::format("{}: read: {}", name_, std::strerror(errno)));
  }
  closed_ = true;
  return {ReadStatus::kClosed, 0};
}

bool is_supported_baud(int baud) {
  speed_t s;
  return speed_of(baud, s);
}

FdReader open_serial_port(const std::string& path, int baud) {
  speed_t speed;
  if (!speed_of(baud, speed)) {
    std::string list;
    for (const auto& e : kBauds) list += fmt::format("{}{}", list.empty() ? "" : ", ", e.baud);
    throw InputError(fmt::format("{}: baud rate {} not supported (one of {})", path, baud, list));
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) throw InputError(fmt::format("{}: cannot open: {}", path, std::strerror(errno)));
  FdReader reader(fd, true, path);
  termios tio{};
  if (::tcgetattr(fd, &tio) != 0)
    throw InputError(fmt::format("{}: not a serial port ({})", path, std::strerror(errno)),
                     Remedy::kUseStdin);
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cc[VMIN] = 0;  // reads return what is there; poll() does the waiting
  tio.c_cc[VTIME] = 0;
  if (::cfsetispeed(&tio, speed) != 0 || ::cfsetospeed(&tio, speed) != 0)
    throw InputError(fmt::format("{}: cannot set {} baud: {}", path, baud, std::strerror(errno)));
  // TCSANOW, not TCSAFLUSH: what the device sent before the port was opened is data too.
  if (::tcsetattr(fd, TCSANOW, &tio) != 0)
    throw InputError(fmt::format("{}: cannot configure: {}", path, std::strerror(errno)));
  return reader;
}

FdReader stdin_reader() { return FdReader(STDIN_FILENO, false, "stdin"); }

}  // namespace plumb::capture
