// Byte streams: a pseudo-terminal opened as a serial port, a pipe read as standard input
// would be; data, timeouts and the end of the stream.

#include "plumb/capture/serial_port.hpp"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <string>

#include "plumb/core/error.hpp"

namespace plumb::capture {
namespace {

TEST(SerialPort, PtyReadsDataThenReportsTheHangUp) {
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string slave = ::ptsname(master);
  FdReader r = open_serial_port(slave, 115200);
  char buf[64];
  EXPECT_EQ(r.read_some(buf, sizeof buf, 10).status, ReadStatus::kTimeout);
  ASSERT_EQ(::write(master, "1,2,3\r\n", 7), 7);
  const ReadResult got = r.read_some(buf, sizeof buf, 1000);
  ASSERT_EQ(got.status, ReadStatus::kData);
  EXPECT_EQ(std::string(buf, got.bytes), "1,2,3\r\n");  // raw: no CR/LF translation
  ::close(master);
  EXPECT_EQ(r.read_some(buf, sizeof buf, 1000).status, ReadStatus::kClosed);
  EXPECT_TRUE(r.closed());
}

TEST(SerialPort, PipeEndOfFileIsClosedAfterTheData) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  FdReader r(fds[0], true, "pipe");
  ASSERT_EQ(::write(fds[1], "abc", 3), 3);
  ::close(fds[1]);
  char buf[8];
  const ReadResult got = r.read_some(buf, sizeof buf, 1000);
  ASSERT_EQ(got.status, ReadStatus::kData);
  EXPECT_EQ(got.bytes, 3u);
  EXPECT_EQ(r.read_some(buf, sizeof buf, 1000).status, ReadStatus::kClosed);
}

TEST(SerialPort, RefusesWhatIsNotAPortOrABaudRate) {
  EXPECT_THROW(open_serial_port("/nonexistent/ttyACM9", 115200), InputError);
  EXPECT_THROW(open_serial_port("/dev/null", 115200), InputError);  // not a terminal
  EXPECT_THROW(open_serial_port("/dev/null", 12345), InputError);
  EXPECT_TRUE(is_supported_baud(115200));
  EXPECT_FALSE(is_supported_baud(12345));
}

}  // namespace
}  // namespace plumb::capture
