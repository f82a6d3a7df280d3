// The Modbus bus against a libmodbus slave over real TCP sockets and over a real pty (RTU):
// round trips, several slave ids on one bus, timeouts with bounded retries, exception replies,
// link loss and reconnection, urgent requests overtaking queued ones, commands ahead of polls,
// stops that do not wait for the reconnect interval.
#include "drivers/modbus/modbus_bus.h"

#include <gtest/gtest.h>
#include <pty.h>
#include <unistd.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <functional>
#include <memory>

#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/modbus_hil.h"
#include "tests/drivers/helpers/modbus_test_peer.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::ModbusTestPeer;
using testing::run_until;

/// A bus over TCP to a libmodbus slave on this machine (ModbusTestPeer), and requests through
/// it that wait for their answer.
class DriversModbusBus : public ::testing::Test {
 protected:
  /// Starts the peer on a free TCP port and a bus to it (0.1 s replies, two retries) that waits
  /// `reconnect_interval_s` between connection attempts.
  ModbusBus& start_bus(double reconnect_interval_s = 0.05) {
    port_ = peer_->start_tcp();
    EXPECT_GT(port_, 0);
    ModbusBusOptions options = testing::tcp_bus_options(port_, 0.1, 2);
    options.reconnect_interval_s = reconnect_interval_s;
    bus_ = std::make_unique<ModbusBus>(io_, options);
    bus_->start();
    return *bus_;
  }
  /// Reads `count` registers of `slave` from `address` and waits for the answer; its error (the
  /// words in `words` when given).
  std::error_code read_now(int slave, int address, int count,
                           std::vector<std::uint16_t>* words = nullptr) {
    std::error_code result;
    bool answered = false;
    bus_->read(slave, address, count, [&](std::error_code ec, std::vector<std::uint16_t> w) {
      result = ec;
      if (words) *words = std::move(w);
      answered = true;
    });
    EXPECT_TRUE(run_until(io_, [&] { return answered; })) << "no answer";
    return result;
  }
  /// Writes `words` to `slave` at `address` with `request` and waits up to `limit` for the
  /// answer; its error.
  std::error_code write_now(int slave, int address, const std::vector<std::uint16_t>& words,
                            ModbusRequestOptions request = {},
                            std::chrono::milliseconds limit = std::chrono::seconds(5)) {
    std::error_code result;
    bool answered = false;
    bus_->write(
        slave, address, words,
        [&](std::error_code ec) {
          result = ec;
          answered = true;
        },
        request);
    EXPECT_TRUE(run_until(
        io_, [&] { return answered; }, limit))
        << "no answer";
    return result;
  }

  std::unique_ptr<ModbusTestPeer> peer_ = std::make_unique<ModbusTestPeer>();
  int port_ = 0;  ///< the peer's TCP port, once start_bus() started it
  boost::asio::io_context io_;
  std::unique_ptr<ModbusBus> bus_;
};

TEST(DriversModbusEndpoint, ParsesRtuAndTcpWithDefaults) {
  auto rtu = parse_modbus_endpoint("rtu:/dev/ttyUSB0");
  ASSERT_TRUE(rtu.error.empty()) << rtu.error;
  EXPECT_EQ(rtu.endpoint.kind, ModbusEndpoint::Kind::kRtu);
  EXPECT_EQ(rtu.endpoint.device, "/dev/ttyUSB0");
  EXPECT_EQ(rtu.endpoint.baud, 19200);
  EXPECT_EQ(rtu.endpoint.parity, 'E');
  EXPECT_EQ(rtu.endpoint.data_bits, 8);
  EXPECT_EQ(rtu.endpoint.stop_bits, 1);
  auto rtu2 = parse_modbus_endpoint("rtu:/dev/pts/4:9600:8N2");
  ASSERT_TRUE(rtu2.error.empty());
  EXPECT_EQ(rtu2.endpoint.baud, 9600);
  EXPECT_EQ(rtu2.endpoint.parity, 'N');
  EXPECT_EQ(rtu2.endpoint.stop_bits, 2);
  auto tcp = parse_modbus_endpoint("tcp:127.0.0.1:1502");
  ASSERT_TRUE(tcp.error.empty());
  EXPECT_EQ(tcp.endpoint.host, "127.0.0.1");
  EXPECT_EQ(tcp.endpoint.port, 1502);
  EXPECT_EQ(tcp.endpoint.to_string(), "tcp:127.0.0.1:1502");
  EXPECT_FALSE(parse_modbus_endpoint("tcp:host").error.empty());
  EXPECT_FALSE(parse_modbus_endpoint("tcp:host:99999").error.empty());
  EXPECT_FALSE(parse_modbus_endpoint("rtu:/dev/x:fast").error.empty());
  EXPECT_FALSE(parse_modbus_endpoint("rtu:/dev/x:19200:8X1").error.empty());
  EXPECT_FALSE(parse_modbus_endpoint("udp:1.2.3.4:502").error.empty());
}

TEST_F(DriversModbusBus, WritesAndReadsBackOverTcp) {
  ModbusBus& bus = start_bus();
  const std::error_code write_ec = write_now(1, 10, {0x1234, 0xBEEF, 7});
  EXPECT_FALSE(write_ec) << write_ec.message();
  std::vector<std::uint16_t> got;
  const std::error_code read_ec = read_now(1, 10, 3, &got);
  ASSERT_FALSE(read_ec) << read_ec.message();
  EXPECT_EQ(got, (std::vector<std::uint16_t>{0x1234, 0xBEEF, 7}));
  EXPECT_EQ(peer_->reg(1, 11), 0xBEEF);
  EXPECT_TRUE(bus.link_up());
}

TEST_F(DriversModbusBus, SeveralSlaveIdsAreServedInTurnWithoutMixingUp) {
  ModbusBus& bus = start_bus();
  int done = 0;
  for (int i = 0; i < 50; ++i) {
    const int slave = 1 + i % 3;
    bus.write(slave, 0, {static_cast<std::uint16_t>(slave * 100 + i)}, [&](std::error_code ec) {
      EXPECT_FALSE(ec);
      ++done;
    });
  }
  run_until(io_, [&] { return done == 50; });
  EXPECT_EQ(done, 50);
  // The last write of each slave id is what it holds.
  EXPECT_EQ(peer_->reg(1, 0), 100 + 48);
  EXPECT_EQ(peer_->reg(2, 0), 200 + 49);
  EXPECT_EQ(peer_->reg(3, 0), 300 + 47);
  EXPECT_EQ(peer_->requests(1) + peer_->requests(2) + peer_->requests(3), 50);
}

TEST_F(DriversModbusBus, TimeoutIsRetriedABoundedNumberOfTimes) {
  ModbusBus& bus = start_bus();
  peer_->set_reg(1, 5, 42);
  peer_->drop_next_replies(2);
  std::vector<std::uint16_t> got;
  const std::error_code result = read_now(1, 5, 1, &got);
  ASSERT_FALSE(result) << result.message();
  EXPECT_EQ(got, std::vector<std::uint16_t>{42});
  EXPECT_EQ(bus.stats().retries, 2u);
  EXPECT_EQ(peer_->requests(1), 3);

  // Three lost replies exhaust 1 + 2 attempts.
  peer_->drop_next_replies(3);
  EXPECT_EQ(read_now(1, 5, 1), make_error_code(DriverError::kTimeout));
  EXPECT_EQ(peer_->requests(1), 6);
}

TEST_F(DriversModbusBus, NonRetryableWriteIsSentExactlyOnce) {
  start_bus();
  peer_->drop_next_replies(1);
  EXPECT_EQ(write_now(1, 3, {9}, {.retry = false}), make_error_code(DriverError::kTimeout));
  EXPECT_EQ(peer_->requests(1), 1);
  EXPECT_EQ(peer_->reg(1, 3), 9);  // executed although the reply was lost
}

TEST_F(DriversModbusBus, ExceptionRepliesAreReportedNotRetried) {
  start_bus();
  const std::error_code result = read_now(1, 61, 1);
  EXPECT_EQ(result, make_error_code(modbus::ExceptionCode::kIllegalDataAddress));
  EXPECT_EQ(result.category(), modbus_exception_category());
  EXPECT_EQ(peer_->requests(1), 1);
}

TEST_F(DriversModbusBus, LinkLossIsReportedAndTheBusReconnects) {
  ModbusBus& bus = start_bus();
  std::vector<bool> link_changes;
  bus.set_link_handler([&](bool up, const std::string&) { link_changes.push_back(up); });
  ASSERT_FALSE(write_now(1, 0, {1}));

  peer_->stop();  // the device goes away
  const std::error_code lost = read_now(1, 0, 1);
  EXPECT_TRUE(lost == make_error_code(DriverError::kLinkLost) ||
              lost == make_error_code(DriverError::kNotConnected))
      << lost.message();
  run_until(
      io_, [&] { return link_changes.size() >= 2; }, 1000ms);
  EXPECT_FALSE(bus.link_up());

  peer_ = std::make_unique<ModbusTestPeer>();
  ASSERT_EQ(peer_->start_tcp(port_), port_);
  peer_->set_reg(1, 0, 77);
  std::vector<std::uint16_t> got;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    std::vector<std::uint16_t> words;
    if (!read_now(1, 0, 1, &words)) got = words;
    io_.run_for(20ms);
  }
  EXPECT_EQ(got, std::vector<std::uint16_t>{77});
  EXPECT_TRUE(bus.link_up());
  EXPECT_EQ(bus.stats().reconnects, 1u);
  ASSERT_GE(link_changes.size(), 3u);
  EXPECT_EQ(link_changes.front(), true);
  EXPECT_EQ(link_changes.back(), true);
}

TEST_F(DriversModbusBus, UrgentRequestOvertakesQueuedOnes) {
  ModbusBus& bus = start_bus();
  peer_->set_reply_delay_us(5000);
  std::vector<int> order;
  for (int i = 0; i < 10; ++i) {
    bus.read(1, 0, 1, [&, i](std::error_code, std::vector<std::uint16_t>) { order.push_back(i); });
  }
  bus.write(1, 1, {1}, [&](std::error_code) { order.push_back(100); },
            {.retry = true, .urgent = true});
  run_until(io_, [&] { return order.size() == 11; });
  ASSERT_EQ(order.size(), 11u);
  // At most the request already on the wire goes before the urgent one.
  const auto at = std::find(order.begin(), order.end(), 100) - order.begin();
  EXPECT_LE(at, 1);
}

TEST_F(DriversModbusBus, CommandsGoAheadOfQueuedPolls) {
  ModbusBus& bus = start_bus();
  peer_->set_reply_delay_us(5000);
  std::vector<int> order;
  for (int i = 0; i < 10; ++i) {
    bus.read(1, 0, 1, [&, i](std::error_code, std::vector<std::uint16_t>) { order.push_back(i); },
             {.retry = true, .background = true});
  }
  bus.write(1, 1, {1}, [&](std::error_code) { order.push_back(100); });
  bus.write(1, 2, {1}, [&](std::error_code) { order.push_back(101); });
  run_until(io_, [&] { return order.size() == 12; });
  ASSERT_EQ(order.size(), 12u);
  // At most the poll already on the wire goes first; the commands keep their own order.
  const auto first = std::find(order.begin(), order.end(), 100) - order.begin();
  EXPECT_LE(first, 1);
  EXPECT_EQ(order[first + 1], 101);
}

TEST_F(DriversModbusBus, AStopDoesNotWaitForTheReconnectInterval) {
  start_bus(30);  // a slow retry policy for ordinary requests
  ASSERT_FALSE(write_now(1, 0, {1}));
  peer_->stop();  // the device goes away and comes back
  EXPECT_TRUE(read_now(1, 0, 1));
  peer_ = std::make_unique<ModbusTestPeer>();
  ASSERT_EQ(peer_->start_tcp(port_), port_);
  // An ordinary request waits for the interval.
  EXPECT_EQ(read_now(1, 0, 1), make_error_code(DriverError::kNotConnected));
  const std::error_code stop = write_now(1, 1, {0x0F0F}, {.retry = true, .urgent = true}, 2000ms);
  EXPECT_FALSE(stop) << stop.message();
  EXPECT_EQ(peer_->reg(1, 1), 0x0F0F);
}

TEST_F(DriversModbusBus, RtuOverAPseudoTerminal) {
  int master = -1, slave = -1;
  char name[256] = {};
  ASSERT_EQ(openpty(&master, &slave, name, nullptr, nullptr), 0);
  ModbusTestPeer peer;
  peer.start_rtu(master, 7);
  boost::asio::io_context io;
  ModbusBusOptions options;
  auto parsed = parse_modbus_endpoint(std::string("rtu:") + name + ":19200:8E1");
  ASSERT_TRUE(parsed.error.empty());
  options.endpoint = parsed.endpoint;
  options.response_timeout_s = 0.2;
  ModbusBus bus(io, options);
  bus.start();
  bool written = false;
  bus.write(7, 20, {0xCAFE, 2}, [&](std::error_code ec) { written = !ec; });
  std::vector<std::uint16_t> got;
  bus.read(7, 20, 2, [&](std::error_code ec, std::vector<std::uint16_t> w) {
    EXPECT_FALSE(ec) << ec.message();
    got = w;
  });
  run_until(io, [&] { return !got.empty(); });
  EXPECT_TRUE(written);
  EXPECT_EQ(got, (std::vector<std::uint16_t>{0xCAFE, 2}));
  EXPECT_EQ(peer.reg(7, 20), 0xCAFE);
  bus.stop();
  peer.stop();
  ::close(slave);
  ::close(master);
}

}  // namespace
}  // namespace flexcast::drivers
