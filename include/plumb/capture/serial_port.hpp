#pragma once
/// @file
/// Byte streams a live recording arrives on: a serial port (termios, raw mode, at a baud
/// rate) or any file descriptor (standard input, a pipe, a pseudo-terminal), read the same
/// way: wait up to a timeout for bytes, and tell data, nothing yet and the end apart.
///
/// The end of a stream is end-of-file on a pipe or file, and a hang-up on a terminal (a USB
/// serial adapter unplugged, the master side of a pseudo-terminal closed), which Linux
/// reports as EIO or POLLHUP. Both are ReadStatus::kClosed; bytes that arrived before it are
/// handed out first.

#include <cstddef>
#include <string>

namespace plumb::capture {

/// What one read found.
enum class ReadStatus {
  kData,     ///< bytes were read
  kTimeout,  ///< nothing arrived within the timeout; the stream is still open
  kClosed,   ///< end of the stream: EOF, or the port hung up or went away
};

struct ReadResult {
  ReadStatus status = ReadStatus::kTimeout;
  std::size_t bytes = 0;  ///< bytes stored, when status is kData
};

/// Reads an open file descriptor with a timeout. Owns the descriptor when asked to.
class FdReader {
 public:
  /// Reads `fd`; closes it on destruction when `owns` is true.
  FdReader(int fd, bool owns, std::string name);
  ~FdReader();
  FdReader(FdReader&& other) noexcept;
  FdReader& operator=(FdReader&& other) noexcept;
  FdReader(const FdReader&) = delete;
  FdReader& operator=(const FdReader&) = delete;

  /// Waits up to `timeout_ms` (0: do not wait, negative: forever) for bytes, and stores up
  /// to `capacity` of them in `buffer`. Throws InputError on a read error other than a
  /// hang-up (EIO on a terminal counts as a hang-up).
  ReadResult read_some(char* buffer, std::size_t capacity, int timeout_ms);

  [[nodiscard]] int fd() const { return fd_; }
  /// For messages: the port's path, or "stdin".
  [[nodiscard]] const std::string& name() const { return name_; }
  /// True once kClosed was returned.
  [[nodiscard]] bool closed() const { return closed_; }

 private:
  int fd_ = -1;
  bool owns_ = false;
  bool closed_ = false;
  std::string name_;
};

/// Baud rates a serial port can be opened at (the POSIX and common Linux termios speeds).
bool is_supported_baud(int baud);

/// Opens a serial port (or a pseudo-terminal's slave) for reading: raw mode (no echo, no
/// line editing, no CR/LF translation, 8 data bits, receiver on, modem lines ignored),
/// `baud` in both directions, non-blocking. Pending input is kept (a device that started
/// talking before the port was opened loses nothing). Throws InputError naming the port
/// when it cannot be opened or configured, or the baud rate is not supported.
FdReader open_serial_port(const std::string& path, int baud);

/// Standard input, not owned (left open).
FdReader stdin_reader();

}  // namespace plumb::capture
