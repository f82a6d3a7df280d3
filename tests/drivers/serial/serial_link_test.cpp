// The serial link over a real pseudo-terminal pair opened here (openpty): bytes both ways,
// ordering, urgent writes, the 250000 baud path, unplugging reported once, wrong ports.
#include "drivers/serial/serial_link.h"

#include <gtest/gtest.h>
#include <pty.h>
#include <termios.h>
#include <unistd.h>

#include <boost/asio/io_context.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdlib>
#include <string>
#include <vector>

#include "tests/drivers/helpers/tty_speed.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;

struct PtyPair {
  int master = -1;
  int slave = -1;
  std::string slave_path;
  PtyPair() {
    char name[256] = {};
    EXPECT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
    slave_path = name;
    // Keep the slave open only through the link under test.
    ::close(slave);
    slave = -1;
  }
  ~PtyPair() {
    if (master >= 0) ::close(master);
  }
  std::string read_master(std::size_t want, std::chrono::milliseconds limit = 2000ms) {
    std::string got;
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (got.size() < want && std::chrono::steady_clock::now() < deadline) {
      fd_set set;
      FD_ZERO(&set);
      FD_SET(master, &set);
      timeval tv{0, 20000};
      if (select(master + 1, &set, nullptr, nullptr, &tv) > 0) {
        char buffer[512];
        const ssize_t n = ::read(master, buffer, sizeof buffer);
        if (n > 0) got.append(buffer, static_cast<std::size_t>(n));
      }
    }
    return got;
  }
};

void run_until(boost::asio::io_context& io, const std::function<bool()>& done,
               std::chrono::milliseconds limit = 3000ms) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (!done() && std::chrono::steady_clock::now() < deadline) {
    io.run_for(10ms);
    if (io.stopped()) io.restart();
  }
}

TEST(DriversSerialLink, OpensPtyWithTermiosAndCarriesBytesBothWays) {
  PtyPair pty;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({pty.slave_path, 115200})) << link.error_text();
  EXPECT_EQ(link.backend(), SerialBackend::kTermios);
  std::string received;
  link.start_reading([&](std::error_code ec, std::string_view bytes) {
    ASSERT_FALSE(ec);
    received.append(bytes);
  });
  const std::string banner = "start\necho:Marlin\n";
  ASSERT_EQ(::write(pty.master, banner.data(), banner.size()), static_cast<ssize_t>(banner.size()));
  run_until(io, [&] { return received.size() >= banner.size(); });
  EXPECT_EQ(received, banner);

  link.write("N1 G28*18\n");
  link.write("N2 M105*37\n");
  io.run_for(50ms);
  EXPECT_EQ(pty.read_master(21), "N1 G28*18\nN2 M105*37\n");
}

TEST(DriversSerialLink, RawModeKeepsEveryByte) {
  PtyPair pty;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({pty.slave_path, 115200}));
  std::string all;
  for (int i = 0; i < 256; ++i) all += static_cast<char>(i);
  std::string received;
  link.start_reading([&](std::error_code, std::string_view bytes) { received.append(bytes); });
  ASSERT_EQ(::write(pty.master, all.data(), all.size()), 256);
  run_until(io, [&] { return received.size() >= 256; });
  EXPECT_EQ(received, all);  // no CR/LF translation, no echo, no XON/XOFF eaten
}

TEST(DriversSerialLink, Sets250000BaudOnATty) {
  // 250000 has no Bxxx constant: it must go through termios2 (BOTHER), and really be set.
  PtyPair pty;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({pty.slave_path, 250000})) << link.error_text();
  EXPECT_TRUE(link.is_open());
  const testing::TtySpeed fast = testing::read_tty_speed(pty.master);
  ASSERT_TRUE(fast.ok);
  EXPECT_TRUE(fast.custom) << "250000 baud must be set as a rate in bit/s (BOTHER)";
  EXPECT_EQ(fast.output_baud, 250000u);
  EXPECT_EQ(fast.input_baud, 250000u);
  // The standard rate path: a reopen at 115200 replaces it.
  link.close();
  ASSERT_FALSE(link.open({pty.slave_path, 115200})) << link.error_text();
  const testing::TtySpeed standard = testing::read_tty_speed(pty.master);
  ASSERT_TRUE(standard.ok);
  EXPECT_FALSE(standard.custom);
  EXPECT_EQ(standard.output_baud, 115200u);
}

TEST(DriversSerialLink, UrgentWriteGoesAheadOfQueuedWrites) {
  PtyPair pty;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({pty.slave_path, 115200}));
  // Queue several writes without running the loop, then an urgent one.
  link.write("AAAA\n");
  link.write("BBBB\n");
  link.write("CCCC\n");
  bool urgent_done = false;
  link.write_urgent("M112\n", [&](std::error_code ec) { urgent_done = !ec; });
  run_until(io, [&] { return urgent_done && link.queued_bytes() == 0; });
  EXPECT_TRUE(urgent_done);
  const std::string got = pty.read_master(20);
  // The first write had started before the urgent one was queued; M112 overtakes the rest.
  EXPECT_EQ(got, "AAAA\nM112\nBBBB\nCCCC\n");
}

TEST(DriversSerialLink, ClosedPeerIsReportedOnceAsUnplugged) {
  auto pty = std::make_unique<PtyPair>();
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({pty->slave_path, 115200}));
  int errors = 0;
  int data_calls = 0;
  std::error_code last;
  link.start_reading([&](std::error_code ec, std::string_view) {
    if (ec) {
      ++errors;
      last = ec;
    } else {
      ++data_calls;
    }
  });
  pty.reset();  // the other end goes away (EIO on the slave)
  run_until(io, [&] { return errors > 0; });
  // Keep running: a link that spins on EIO would call the handler again and again.
  io.restart();
  io.run_for(200ms);
  EXPECT_EQ(errors, 1);
  EXPECT_EQ(last, make_error_code(DriverError::kLinkLost));
  EXPECT_FALSE(link.is_open());
  EXPECT_LE(data_calls, 1);
}

TEST(DriversSerialLink, CloseCompletesEveryQueuedAndInFlightWriteOnceWithAnError) {
  PtyPair pty;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({pty.slave_path, 115200}));
  // Nobody reads the master: a big write stays in flight, the urgent ones queue behind it.
  std::vector<std::error_code> results(3, make_error_code(DriverError::kBusy));
  std::vector<int> calls(3, 0);
  for (int i = 0; i < 3; ++i) {
    link.write_urgent(std::string(i == 0 ? 256 * 1024 : 6, 'x'), [&, i](std::error_code ec) {
      results[i] = ec;
      ++calls[i];
    });
  }
  link.close();
  run_until(io, [&] { return calls[0] && calls[1] && calls[2]; });
  io.restart();
  io.run_for(100ms);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(calls[i], 1) << "write " << i;
    EXPECT_EQ(results[i], make_error_code(DriverError::kAborted)) << "write " << i;
  }
}

TEST(DriversSerialLink, ACompletionOfTheOldGenerationNeverTouchesTheReopenedLink) {
  PtyPair first;
  PtyPair second;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({first.slave_path, 115200}));
  const std::uint64_t before = link.generation();
  link.write(std::string(256 * 1024, 'x'));  // in flight on the first pty when it is closed
  link.close();
  ASSERT_FALSE(link.open({second.slave_path, 115200}));
  EXPECT_GT(link.generation(), before);
  int a_done = 0, b_done = 0;
  link.write_urgent("A\n", [&](std::error_code ec) { a_done += ec ? 100 : 1; });
  io.run_one();  // the old write's cancellation arrives while A is on the wire
  link.write_urgent("B\n", [&](std::error_code ec) { b_done += ec ? 100 : 1; });
  run_until(io, [&] { return a_done && b_done && link.queued_bytes() == 0; });
  io.restart();
  io.run_for(50ms);
  EXPECT_EQ(second.read_master(4, 500ms), "A\nB\n");  // no write twice, none overlapping
  EXPECT_EQ(a_done, 1);
  EXPECT_EQ(b_done, 1);
}

TEST(DriversSerialLink, APortIsOpenedExclusively) {
  PtyPair pty;
  boost::asio::io_context io;
  SerialLink first(io);
  ASSERT_FALSE(first.open({pty.slave_path, 115200})) << first.error_text();
  SerialLink second(io);
  EXPECT_EQ(second.open({pty.slave_path, 115200}), make_error_code(DriverError::kPortInUse));
  EXPECT_EQ(second.holder_pid(), static_cast<long>(getpid()));
  EXPECT_NE(second.error_text().find("in use by process"), std::string::npos)
      << second.error_text();
  EXPECT_FALSE(second.is_open());
  first.close();
  EXPECT_FALSE(second.open({pty.slave_path, 115200})) << second.error_text();
}

TEST(DriversSerialLink, WrongPortGivesOpenFailedWithAReadableMessage) {
  boost::asio::io_context io;
  SerialLink link(io);
  const std::error_code ec = link.open({"/dev/does-not-exist-ttyUSB9", 115200});
  EXPECT_EQ(ec, make_error_code(DriverError::kOpenFailed));
  EXPECT_NE(link.error_text().find("does not exist"), std::string::npos) << link.error_text();

  EXPECT_EQ(link.open({"/dev/null", 115200}), make_error_code(DriverError::kOpenFailed));
  EXPECT_NE(link.error_text().find("not a terminal"), std::string::npos) << link.error_text();
}

// Opening a real port resets a USB printer (DTR) and takes it from whoever uses it, so this test
// runs only on a port named by the person running it: FLEXCAST_TEST_SERIAL_PORT=/dev/ttyUSB0.
TEST(DriversSerialLink, OpensARealPortThroughLibserialport) {
  const char* chosen = std::getenv("FLEXCAST_TEST_SERIAL_PORT");
  if (!chosen || !*chosen) {
    GTEST_SKIP() << "no real port opted in; set FLEXCAST_TEST_SERIAL_PORT=/dev/ttyUSB0 to test one";
  }
  const std::string path = chosen;
  boost::asio::io_context io;
  SerialLink link(io);
  ASSERT_FALSE(link.open({path, 250000})) << link.error_text();
  EXPECT_EQ(link.backend(), SerialBackend::kLibserialport) << path;
  EXPECT_EQ(link.path(), path);
  link.close();
  EXPECT_FALSE(link.is_open());
  ASSERT_FALSE(link.open({path, 115200})) << link.error_text();
  EXPECT_EQ(link.backend(), SerialBackend::kLibserialport);
}

}  // namespace
}  // namespace flexcast::drivers
