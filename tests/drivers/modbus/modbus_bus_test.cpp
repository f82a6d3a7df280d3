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

#include "tests/drivers/helpers/hil.h"
#include "tests/drivers/helpers/modbus_test_peer.h"

namespace flexcast::drivers {
namespace {

using namespace std::chrono_literals;
using testing::ModbusTestPeer;
using testing::run_until;

ModbusBusOptions tcp_options(int port) {
  ModbusBusOptions options;
  options.endpoint.kind = ModbusEndpoint::Kind::kTcp;
  options.endpoint.port = port;
  options.response_timeout_s = 0.1;
  options.retries = 2;
  options.reconnect_interval_s = 0.05;
  return options;
}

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

TEST(DriversModbusBus, WritesAndReadsBackOverTcp) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  ASSERT_GT(port, 0);
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  bool written = false;
  bus.write(1, 10, {0x1234, 0xBEEF, 7}, [&](std::error_code ec) { written = !ec; });
  std::vector<std::uint16_t> got;
  std::error_code read_ec = make_error_code(DriverError::kTimeout);
  bus.read(1, 10, 3, [&](std::error_code ec, std::vector<std::uint16_t> words) {
    read_ec = ec;
    got = std::move(words);
  });
  run_until(io, [&] {
    return !got.empty() || (read_ec && read_ec != make_error_code(DriverError::kTimeout));
  });
  EXPECT_TRUE(written);
  ASSERT_FALSE(read_ec) << read_ec.message();
  EXPECT_EQ(got, (std::vector<std::uint16_t>{0x1234, 0xBEEF, 7}));
  EXPECT_EQ(peer.reg(1, 11), 0xBEEF);
  EXPECT_TRUE(bus.link_up());
}

TEST(DriversModbusBus, SeveralSlaveIdsAreServedInTurnWithoutMixingUp) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  int done = 0;
  for (int i = 0; i < 50; ++i) {
    const int slave = 1 + i % 3;
    bus.write(slave, 0, {static_cast<std::uint16_t>(slave * 100 + i)}, [&](std::error_code ec) {
      EXPECT_FALSE(ec);
      ++done;
    });
  }
  run_until(io, [&] { return done == 50; });
  EXPECT_EQ(done, 50);
  // The last write of each slave id is what it holds.
  EXPECT_EQ(peer.reg(1, 0), 100 + 48);
  EXPECT_EQ(peer.reg(2, 0), 200 + 49);
  EXPECT_EQ(peer.reg(3, 0), 300 + 47);
  EXPECT_EQ(peer.requests(1) + peer.requests(2) + peer.requests(3), 50);
}

TEST(DriversModbusBus, TimeoutIsRetriedABoundedNumberOfTimes) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  peer.set_reg(1, 5, 42);
  peer.drop_next_replies(2);
  std::vector<std::uint16_t> got;
  std::error_code result = make_error_code(DriverError::kBusy);
  bus.read(1, 5, 1, [&](std::error_code ec, std::vector<std::uint16_t> w) {
    result = ec;
    got = w;
  });
  run_until(io, [&] { return result != make_error_code(DriverError::kBusy); });
  ASSERT_FALSE(result) << result.message();
  EXPECT_EQ(got, std::vector<std::uint16_t>{42});
  EXPECT_EQ(bus.stats().retries, 2u);
  EXPECT_EQ(peer.requests(1), 3);

  // Three lost replies exhaust 1 + 2 attempts.
  peer.drop_next_replies(3);
  result = make_error_code(DriverError::kBusy);
  bus.read(1, 5, 1, [&](std::error_code ec, std::vector<std::uint16_t>) { result = ec; });
  run_until(io, [&] { return result != make_error_code(DriverError::kBusy); });
  EXPECT_EQ(result, make_error_code(DriverError::kTimeout));
  EXPECT_EQ(peer.requests(1), 6);
}

TEST(DriversModbusBus, NonRetryableWriteIsSentExactlyOnce) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  peer.drop_next_replies(1);
  std::error_code result = make_error_code(DriverError::kBusy);
  bus.write(1, 3, {9}, [&](std::error_code ec) { result = ec; }, {.retry = false});
  run_until(io, [&] { return result != make_error_code(DriverError::kBusy); });
  EXPECT_EQ(result, make_error_code(DriverError::kTimeout));
  EXPECT_EQ(peer.requests(1), 1);
  EXPECT_EQ(peer.reg(1, 3), 9);  // executed although the reply was lost
}

TEST(DriversModbusBus, ExceptionRepliesAreReportedNotRetried) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  std::error_code result = make_error_code(DriverError::kBusy);
  bus.read(1, 61, 1, [&](std::error_code ec, std::vector<std::uint16_t>) { result = ec; });
  run_until(io, [&] { return result != make_error_code(DriverError::kBusy); });
  EXPECT_EQ(result, make_error_code(modbus::ExceptionCode::kIllegalDataAddress));
  EXPECT_EQ(result.category(), modbus_exception_category());
  EXPECT_EQ(peer.requests(1), 1);
}

TEST(DriversModbusBus, LinkLossIsReportedAndTheBusReconnects) {
  auto peer = std::make_unique<ModbusTestPeer>();
  const int port = peer->start_tcp();
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  std::vector<bool> link_changes;
  bus.set_link_handler([&](bool up, const std::string&) { link_changes.push_back(up); });
  bus.start();
  bool ok = false;
  bus.write(1, 0, {1}, [&](std::error_code ec) { ok = !ec; });
  run_until(io, [&] { return ok; });
  ASSERT_TRUE(ok);

  peer->stop();  // the device goes away
  std::error_code lost;
  bus.read(1, 0, 1, [&](std::error_code ec, std::vector<std::uint16_t>) {
    lost = ec ? ec : make_error_code(DriverError::kBusy);
  });
  run_until(io, [&] { return bool(lost); });
  EXPECT_TRUE(lost == make_error_code(DriverError::kLinkLost) ||
              lost == make_error_code(DriverError::kNotConnected))
      << lost.message();
  run_until(
      io, [&] { return link_changes.size() >= 2; }, 1000ms);
  EXPECT_FALSE(bus.link_up());

  peer = std::make_unique<ModbusTestPeer>();
  ASSERT_EQ(peer->start_tcp(port), port);
  peer->set_reg(1, 0, 77);
  std::vector<std::uint16_t> got;
  const auto deadline = std::chrono::steady_clock::now() + 3s;
  while (got.empty() && std::chrono::steady_clock::now() < deadline) {
    bool answered = false;
    bus.read(1, 0, 1, [&](std::error_code ec, std::vector<std::uint16_t> w) {
      answered = true;
      if (!ec) got = w;
    });
    run_until(io, [&] { return answered; });
    io.run_for(20ms);
  }
  EXPECT_EQ(got, std::vector<std::uint16_t>{77});
  EXPECT_TRUE(bus.link_up());
  EXPECT_EQ(bus.stats().reconnects, 1u);
  ASSERT_GE(link_changes.size(), 3u);
  EXPECT_EQ(link_changes.front(), true);
  EXPECT_EQ(link_changes.back(), true);
}

TEST(DriversModbusBus, UrgentRequestOvertakesQueuedOnes) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  peer.set_reply_delay_us(5000);
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  std::vector<int> order;
  for (int i = 0; i < 10; ++i) {
    bus.read(1, 0, 1, [&, i](std::error_code, std::vector<std::uint16_t>) { order.push_back(i); });
  }
  bus.write(1, 1, {1}, [&](std::error_code) { order.push_back(100); },
            {.retry = true, .urgent = true});
  run_until(io, [&] { return order.size() == 11; });
  ASSERT_EQ(order.size(), 11u);
  // At most the request already on the wire goes before the urgent one.
  const auto at = std::find(order.begin(), order.end(), 100) - order.begin();
  EXPECT_LE(at, 1);
}

TEST(DriversModbusBus, CommandsGoAheadOfQueuedPolls) {
  ModbusTestPeer peer;
  const int port = peer.start_tcp();
  peer.set_reply_delay_us(5000);
  boost::asio::io_context io;
  ModbusBus bus(io, tcp_options(port));
  bus.start();
  std::vector<int> order;
  for (int i = 0; i < 10; ++i) {
    bus.read(1, 0, 1, [&, i](std::error_code, std::vector<std::uint16_t>) { order.push_back(i); },
             {.retry = true, .background = true});
  }
  bus.write(1, 1, {1}, [&](std::error_code) { order.push_back(100); });
  bus.write(1, 2, {1}, [&](std::error_code) { order.push_back(101); });
  run_until(io, [&] { return order.size() == 12; });
  ASSERT_EQ(order.size(), 12u);
  // At most the poll already on the wire goes first; the commands keep their own order.
  const auto first = std::find(order.begin(), order.end(), 100) - order.begin();
  EXPECT_LE(first, 1);
  EXPECT_EQ(order[first + 1], 101);
}

TEST(DriversModbusBus, AStopDoesNotWaitForTheReconnectInterval) {
  auto peer = std::make_unique<ModbusTestPeer>();
  const int port = peer->start_tcp();
  boost::asio::io_context io;
  ModbusBusOptions options = tcp_options(port);
  options.reconnect_interval_s = 30;  // a slow retry policy for ordinary requests
  ModbusBus bus(io, options);
  bus.start();
  bool ok = false;
  bus.write(1, 0, {1}, [&](std::error_code ec) { ok = !ec; });
  run_until(io, [&] { return ok; });
  ASSERT_TRUE(ok);
  peer->stop();  // the device goes away and comes back
  std::error_code lost;
  bus.read(1, 0, 1, [&](std::error_code ec, std::vector<std::uint16_t>) {
    lost = ec ? ec : make_error_code(DriverError::kBusy);
  });
  run_until(io, [&] { return bool(lost); });
  peer = std::make_unique<ModbusTestPeer>();
  ASSERT_EQ(peer->start_tcp(port), port);
  std::error_code poll = make_error_code(DriverError::kBusy);
  bus.read(1, 0, 1, [&](std::error_code ec, std::vector<std::uint16_t>) { poll = ec; });
  run_until(io, [&] { return poll != make_error_code(DriverError::kBusy); });
  EXPECT_EQ(poll, make_error_code(DriverError::kNotConnected));  // waits for the interval
  std::error_code stop = make_error_code(DriverError::kBusy);
  bus.write(1, 1, {0x0F0F}, [&](std::error_code ec) { stop = ec; },
            {.retry = true, .urgent = true});
  run_until(
      io, [&] { return stop != make_error_code(DriverError::kBusy); }, 2000ms);
  EXPECT_FALSE(stop) << stop.message();
  EXPECT_EQ(peer->reg(1, 1), 0x0F0F);
}

TEST(DriversModbusBus, RtuOverAPseudoTerminal) {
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
